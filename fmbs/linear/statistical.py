"""Statistical (Gaussian) linearization: harmonic balance at the RMS response, iterated with the
covariance analysis to a self-consistent solution (Dietz et al., §4; Roberts & Spanos,
*Random Vibration and Statistical Linearization*, 1990, ch. 5).

Each nonlinear element e named in ``amplitudes`` is replaced by its Gaussian describing
function at the standard deviation σ_e of its argument (``linearize(describing={"kind":
"gauss", ...})``: N = E[f'(x̄ + σ ξ)], ξ standard normal): a user force by its hook (the
wheel–rail contact, named by the element), a force family by its law (describing.py, named
by (element, law coordinate), e.g. ("damper", "ld") for a damper's rate). The argument is an
output of the quasi-linear system, a channel or a linear combination of channels and inputs
(the wheelset's lateral displacement relative to the rails, y − (y_left + y_right)/2, say);
its RMS under the excitation, from ``covariance``, is the new σ_e. The map σ → RMS(σ) is
iterated as a damped fixed point in u = log σ (dimensionless, and σ stays positive),

    u_(k+1) = u_k + β f_k,   f_k = log RMS(σ_k) − u_k,   0 < β ≤ 1 (``relaxation``),

accelerated by Anderson mixing of depth ``ANDERSON_DEPTH`` (Walker & Ni, SIAM J. Numer. Anal.
49 (2011), eq. 2.1–2.2 with mixing β): u_(k+1) = u_k + β f_k − (ΔU + β ΔF) γ, γ the least
squares solution of ΔF γ ≈ f_k over the last differences of u and f. From a given σ or from the
RMS of the plain linearization (the tangents at the operating point), until max_e |RMS_e(σ_k) −
σ_(k,e)| / σ_(k,e) ≤ ``tol``. β < 1 damps the oscillation of the plain iteration where RMS(σ)
falls steeply with σ (a hardening spring: the slope of the map tends to −1 as the nonlinearity
grows); the mixing removes the slow convergence of β < 1 where the map is flat (the ICE-1
coach's four contacts at 200 km/h: 11 linearizations damped, 7 mixed, at tol 1e-3). A
quasi-linear system that turns unstable on the way has no stationary covariance: ValueError
naming its unstable modes (covariance.check_stable) and the σ at which it happened (an
accelerated step into it is retried as the plain damped step first); so does a run that does
not converge in ``max_iterations``.
"""

from dataclasses import dataclass, field

import numpy as np

from .covariance import Covariance, check_stable, covariance
from .linearize import LinearSystem, linearize
from .statespace import StateSpace

#: defaults: relative tolerance of the fixed point, relaxation factor β, iteration limit
TOL = 1e-4
RELAXATION = 0.5
MAX_ITERATIONS = 50
#: differences kept by the Anderson mixing (0: the plain damped iteration)
ANDERSON_DEPTH = 3
#: name prefix of the amplitude outputs appended to the quasi-linear system
PREFIX = "amplitude/"


@dataclass
class StatisticalLinearization:
    """Result of ``statistical_linearization``: the quasi-linear ``linear`` system at the
    self-consistent standard deviations ``sigma`` ({key of ``amplitudes``: σ} in the units of
    its amplitude output), its ``covariance`` (the requested outputs, then one
    ``"amplitude/<element>"`` or ``"amplitude/<element>/<coordinate>"`` output per key), the
    σ fed to each linearization (``history``, a list of dicts) with the RMS that came out
    (``responses``), the ``iterations`` taken, the last relative ``residual`` max |RMS − σ|/σ,
    and, when started from the plain linearization, its covariance (``plain``, same outputs)
    and σ (``history[0]``)."""

    linear: LinearSystem
    sigma: dict
    covariance: Covariance
    history: list
    responses: list
    iterations: int
    residual: float
    plain: Covariance = field(default=None, repr=False)

    @property
    def rms(self):
        """{output: RMS} of the quasi-linear covariance (requested outputs and amplitudes)."""
        return dict(zip(self.covariance.outputs, self.covariance.rms))


def _label(key):
    """The amplitude output's name of a key: "amplitude/<element>[/<coordinate>]"."""
    return PREFIX + ("/".join(key) if isinstance(key, tuple) else key)


def _combinations(amplitudes):
    """{key: {name: weight}} of ``amplitudes`` (a name or {name: weight} per key, a key an
    element name or an (element, law coordinate) pair)."""
    if not isinstance(amplitudes, dict) or not amplitudes:
        raise TypeError("statistical linearization: `amplitudes` must be a non-empty dict "
                        "{element or (element, coordinate): amplitude output}, the output a "
                        "channel name or {channel or input: weight}.")
    out = {}
    for element, spec in amplitudes.items():
        if not (isinstance(element, str) or (isinstance(element, tuple) and len(element) == 2
                                             and all(isinstance(k, str) for k in element))):
            raise TypeError(f"statistical linearization: the key {element!r} of `amplitudes` "
                            f"must be an element name or an (element, law coordinate) pair.")
        combo = {spec: 1.0} if isinstance(spec, str) else spec
        if not isinstance(combo, dict) or not combo:
            raise TypeError(f"statistical linearization: the amplitude output of '{element}' "
                            f"must be a channel name or a non-empty dict {{name: weight}}, got "
                            f"{spec!r}.")
        for name, w in combo.items():
            if not isinstance(name, str) or not np.isfinite(w):
                raise ValueError(f"statistical linearization: the amplitude output of "
                                 f"'{element}' has the term {name!r}: {w!r}; names must be "
                                 f"strings and weights finite numbers.")
        out[element] = {name: float(w) for name, w in combo.items()}
    return out


def _channels(outputs, combos, input_names):
    """The outputs linearize must give: the requested ones, then the channels (not inputs)
    of the amplitude combinations, each once."""
    names = list(outputs)
    for combo in combos.values():
        names += [n for n in combo if n not in input_names and n not in names]
    return names


def _with_amplitudes(ls, combos, n_requested):
    """A StateSpace of ``ls`` with its first ``n_requested`` outputs and one amplitude output
    per element (C, D rows of the combination)."""
    rows_C, rows_D, names, units = [], [], [], []
    for element, combo in combos.items():
        c, d = np.zeros(ls.n_states), np.zeros(len(ls.inputs))
        unit = None
        for name, w in combo.items():
            if name in ls.inputs:
                d[ls.inputs.index(name)] += w
                continue
            if name not in ls.outputs:
                raise ValueError(f"statistical linearization: the amplitude output of "
                                 f"'{element}' names '{name}', which is neither an input "
                                 f"({ls.inputs[:4]}...) nor one output of the linear system "
                                 f"(a channel with components needs one, e.g. "
                                 f"'{name}[y]').")
            k = ls.outputs.index(name)
            c += w * ls.C[k]
            d += w * ls.D[k]
            unit = unit or ls.output_units[k]
        rows_C.append(c)
        rows_D.append(d)
        names.append(_label(element))
        units.append(unit or "")
    keep = slice(0, n_requested)
    return StateSpace(ls.A, ls.B, np.vstack([ls.C[keep]] + rows_C),
                      np.vstack([ls.D[keep]] + rows_D), ls.states, ls.inputs,
                      ls.outputs[keep] + names, ls.output_units[keep] + units)


def _amplitudes(cov, combos):
    """{element: RMS of its amplitude output}; ValueError for an element not excited."""
    rms = dict(zip(cov.outputs, cov.rms))
    out = {}
    for element in combos:
        s = float(rms[_label(element)])
        if not (np.isfinite(s) and s > 0.0):
            raise ValueError(f"statistical linearization: the amplitude output of "
                             f"'{element}' has RMS {s!r} under the excitation: the element is "
                             f"not excited, so its Gaussian describing function is undefined; "
                             f"leave it out of `amplitudes`.")
        out[element] = s
    return out


def _fmt(sigma):
    return ", ".join(f"{_label(e)[len(PREFIX):]} = {s:.5g}" for e, s in sigma.items())


def _describing(sigma):
    """linearize's ``describing`` of σ: {element: σ} for a user force's hook, {element:
    {coordinate: σ}} for a family's law."""
    amplitudes = {}
    for key, s in sigma.items():
        if isinstance(key, tuple):
            amplitudes.setdefault(key[0], {})[key[1]] = s
        else:
            amplitudes[key] = s
    return {"amplitudes": amplitudes, "kind": "gauss"}


class _Anderson:
    """Anderson mixing of the fixed point u = log σ (module docstring): `step` gives the next
    σ from σ_k and RMS(σ_k); `plain` the damped step from the last σ_k alone (and forgets the
    differences), for an accelerated step that failed."""

    def __init__(self, keys, beta, depth=None):
        self.keys, self.beta = keys, beta
        self.depth = ANDERSON_DEPTH if depth is None else depth
        self.u, self.f = [], []
        self.accelerated = False

    def step(self, sigma, out):
        u = np.log([sigma[e] for e in self.keys])
        f = np.log([out[e] for e in self.keys]) - u
        self.u, self.f = (self.u + [u])[-self.depth - 1:], (self.f + [f])[-self.depth - 1:]
        nxt = u + self.beta * f
        self.accelerated = False
        if len(self.u) > 1:
            dU = np.diff(np.array(self.u), axis=0).T
            dF = np.diff(np.array(self.f), axis=0).T
            gamma = np.linalg.lstsq(dF, f, rcond=None)[0]
            mixed = nxt - (dU + self.beta * dF) @ gamma
            if np.all(np.isfinite(mixed)):
                nxt, self.accelerated = mixed, True
        return dict(zip(self.keys, np.exp(nxt).tolist()))

    def plain(self):
        u, f = self.u[-1], self.f[-1]
        self.u, self.f, self.accelerated = [u], [f], False
        return dict(zip(self.keys, np.exp(u + self.beta * f).tolist()))


def statistical_linearization(system, q, v, excitation, amplitudes, *, u=None, t=0.0,
                              outputs=(), sigma0=None, method="lyapunov", order=0, tol=TOL,
                              relaxation=RELAXATION, max_iterations=MAX_ITERATIONS,
                              covariance_options=None):
    """The Gaussian equivalent linearization of ``system`` about the steady motion or
    equilibrium (q, v) under ``excitation`` (excitation.Excitation): module docstring.

    ``amplitudes``: {element or (element, law coordinate): amplitude output}, the output
    whose RMS is the σ: a channel or state of the linearization
    ("force/contact_1/lateral_displacement") or a linear combination {channel or input:
    weight}. ``outputs``: further outputs (as ``linearize`` takes them) whose covariance is
    wanted. ``sigma0``: {key of ``amplitudes``: σ} to start from (default: the RMS of the
    plain linearization). ``method``, ``order`` and ``covariance_options`` (a dict:
    ``rtol``, ``pade_tol``, ``delay_bandwidth``) go to ``covariance`` (``order`` for the final
    covariance only; the iteration needs variances).
    ``tol``: relative tolerance of the fixed point; ``relaxation`` β in (0, 1].

    Returns a ``StatisticalLinearization``. Raises ValueError if a quasi-linear system on the
    way is unstable (naming its modes), if an element is not excited, or if the iteration
    does not converge in ``max_iterations``."""
    if not (np.isfinite(tol) and tol > 0.0):
        raise ValueError(f"statistical linearization: `tol` must be positive, got {tol!r}.")
    if not (np.isfinite(relaxation) and 0.0 < relaxation <= 1.0):
        raise ValueError(f"statistical linearization: `relaxation` must be in (0, 1], got "
                         f"{relaxation!r}.")
    if int(max_iterations) != max_iterations or max_iterations < 1:
        raise ValueError(f"statistical linearization: `max_iterations` must be a positive "
                         f"integer, got {max_iterations!r}.")
    outputs = [outputs] if isinstance(outputs, str) else list(outputs)
    options = dict(covariance_options or {})
    input_names = list(getattr(system, "input_names", []))
    combos = _combinations(amplitudes)
    channels = _channels(outputs, combos, input_names)

    def quasi_linear(sigma):
        describing = None if sigma is None else _describing(sigma)
        ls = linearize(system, q, v, u, t=t, outputs=channels, describing=describing)
        n_req = len(ls.outputs) - (len(channels) - len(outputs))  # each amplitude term: 1
        return ls, _with_amplitudes(ls, combos, n_req)

    def variances(ss, sigma, it, final=False):
        try:
            check_stable(ss)
        except ValueError as exc:
            at = ("the plain linearization (give `sigma0` to start elsewhere)" if sigma is None
                  else f"iteration {it} (σ: {_fmt(sigma)})")
            raise ValueError(f"statistical linearization: the quasi-linear system of {at} is "
                             f"unstable, so no stationary response exists: {exc}") from None
        return covariance(ss, excitation, method, order=order if final else 0, **options)

    plain = None
    if sigma0 is None:
        _, ss = quasi_linear(None)
        plain = variances(ss, None, 0, final=True)
        sigma = _amplitudes(plain, combos)
    else:
        if not isinstance(sigma0, dict) or set(sigma0) != set(combos):
            raise ValueError(f"statistical linearization: `sigma0` must give σ of every key "
                             f"of `amplitudes` {list(combos)}, got {sigma0!r}.")
        sigma = {e: float(sigma0[e]) for e in combos}
        bad = [e for e, s in sigma.items() if not (np.isfinite(s) and s > 0.0)]
        if bad:
            raise ValueError(f"statistical linearization: `sigma0` of {bad} must be "
                             f"positive and finite.")
    history, responses = [], []
    mixing = _Anderson(list(combos), relaxation)
    for it in range(1, int(max_iterations) + 1):
        try:
            ls, ss = quasi_linear(sigma)
            cov = variances(ss, sigma, it)
        except ValueError:
            if not mixing.accelerated:
                raise
            sigma = mixing.plain()        # the accelerated step: retried as the damped one
            ls, ss = quasi_linear(sigma)
            cov = variances(ss, sigma, it)
        out = _amplitudes(cov, combos)
        history.append(dict(sigma))
        responses.append(out)
        residual = max(abs(out[e] - sigma[e]) / sigma[e] for e in combos)
        if residual <= tol:
            if order:
                cov = variances(ss, sigma, it, final=True)
            return StatisticalLinearization(ls, dict(sigma), cov, history, responses, it,
                                            float(residual), plain)
        sigma = mixing.step(sigma, out)
    raise ValueError(f"statistical linearization: no self-consistent σ within tol = {tol:g} "
                     f"in {max_iterations} iterations (relaxation {relaxation:g}); last σ in: "
                     f"{_fmt(history[-1])}, RMS out: {_fmt(responses[-1])} (relative residual "
                     f"{residual:.3g}); lower `relaxation` or raise `max_iterations`.")
