"""Keys of cached validation runs from the code they ran: a Python file's code without its
comments, docstrings and layout (its syntax tree), so that an edit of the documentation keeps
a cached run and an edit of the code reruns it."""

import ast
import hashlib
from pathlib import Path


def code_digest(path):
    """SHA-256 (hex) of the syntax tree (``ast.dump``) of the Python file ``path`` with every
    docstring removed."""
    tree = ast.parse(Path(path).read_text())
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return hashlib.sha256(ast.dump(tree).encode()).hexdigest()


def model_digests(model_module):
    """(file name, `code_digest`) of a model script's module and of every module of the
    wheel–rail package (the contact element and its tables), which a rail vehicle's runs
    depend on."""
    import wheelrail

    files = [Path(model_module.__file__)]
    files += sorted(Path(wheelrail.__file__).parent.glob("*.py"))
    return [(f.name, code_digest(f)) for f in files]
