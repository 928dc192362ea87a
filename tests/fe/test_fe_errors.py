"""(f) Bad input fails early with a ValueError naming the element, node or argument."""

import numpy as np
import pytest
import scipy.sparse as sp

from fmbs import fe

STEEL = fe.IsotropicMaterial(E=210e9, nu=0.3, rho=7850.0)
RECT = fe.Rectangle(0.05, 0.02)


def cantilever(n_el=4):
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (1, 0, 0), n_el, first_id=10))
    model.add_beams("beam", RECT, STEEL, (0, 1, 0))
    return model


def test_zero_length_beam_names_element():
    nodes = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0.0]])
    model = fe.FEModel(fe.Mesh(nodes, np.array([1, 2, 3, 4])))
    model.add_beams([[1, 2], [2, 3], [3, 4]], RECT, STEEL, (0, 1, 0))
    with pytest.raises(ValueError, match=r"beam element 1 \(nodes 2-3\) has zero length"):
        model.assemble()


def test_unconnected_node_names_node_id():
    nodes = np.array([[0, 0, 0], [1, 0, 0], [5, 5, 5.0]])
    model = fe.FEModel(fe.Mesh(nodes, np.array([7, 8, 99])))
    model.add_beams([[7, 8]], RECT, STEEL, (0, 1, 0))
    with pytest.raises(ValueError, match="node 99 is not connected"):
        model.modal(3)
    model.fix(99, "123456")  # a fully fixed spare node is accepted
    model.assemble()


def test_orientation_parallel_to_axis_names_element():
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (1, 0, 0), 3))
    model.add_beams("beam", RECT, STEEL, (1, 0, 0))
    with pytest.raises(ValueError, match=r"beam element 0 \(nodes 1-2\): orientation"):
        model.assemble()


def test_mechanism_names_dof():
    """Clamp without rz: the beam swings rigidly in the x-y plane about the root."""
    model = cantilever()
    model.fix(10, "12345")
    with pytest.raises(ValueError, match=r"mechanism.*moves node 1[0-4] (uy|rz) most"):
        model.modal(4)


def test_massless_unstiff_dof_is_named():
    K = sp.diags([2.0, 2.0, 0.0] * 5).tocsr()
    M = sp.diags([1.0, 1.0, 0.0] * 5).tocsr()
    with pytest.raises(ValueError, match="no stiffness and no mass at DOF 2"):
        fe.modal_analysis(K, M, 2)


def test_non_finite_data():
    with pytest.raises(ValueError, match="node 2 are not finite"):
        fe.Mesh(np.array([[0, 0, 0], [np.nan, 0, 0]]))
    K = sp.diags([1.0, np.inf, 1.0]).tocsr()
    with pytest.raises(ValueError, match="`K` has non-finite entries"):
        fe.modal_analysis(K, sp.eye(3).tocsr(), 1)


def test_bad_arguments():
    model = cantilever()
    with pytest.raises(ValueError, match="node id 3 is not in the mesh"):
        model.fix(3)
    with pytest.raises(ValueError, match="`dofs` must contain only the digits 1-6"):
        model.fix(10, "127")
    with pytest.raises(ValueError, match="`theory`"):
        model.add_beams("beam", RECT, STEEL, (0, 1, 0), theory="bernoulli")
    with pytest.raises(ValueError, match="`n_modes`"):
        model.modal(0)
    with pytest.raises(ValueError, match="`inertia` at node 12"):
        model.add_point_mass(12, 1.0, np.ones((2, 2)))
