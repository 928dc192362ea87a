"""NASTRAN bulk-data reader: formats, cards, equivalence with models built in Python, errors.

The reference cantilever is the steel beam of test_beam_modes.py: L = 1 m along x, 10
elements, Rectangle(b=0.05 along local y, h=0.02 along local z), orientation (0, 1, 0),
clamped at node 1. In NASTRAN terms PBARL BAR has DIM1 along z_elem and DIM2 along y_elem,
so the deck writes DIM1 = 0.02, DIM2 = 0.05 with v = (0, 1, 0).
"""

import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from fmbs import fe
from fmbs.fe.nastran import BulkDataWarning, parse_real

STEEL = fe.IsotropicMaterial(E=2.1e11, nu=0.3, rho=7850.0)
RECT = fe.Rectangle(0.05, 0.02)
N_EL = 10
COORDS = ["0.", ".1", ".2", ".3", ".4", ".5", ".6", ".7", ".8", ".9", "1."]


# --------------------------------------------------------------------------- deck writers

def card(fmt, name, *fields):
    """One card in small ('small'), large ('large') or free ('free') field format."""
    fields = [str(f) for f in fields]
    if fmt == "free":
        chunks = [fields[i:i + 8] for i in range(0, max(len(fields), 1), 8)]
        lines = [",".join([name] + chunks[0])]
        lines += [",".join(["+"] + c) for c in chunks[1:]]
        return "\n".join(lines) + "\n"
    if fmt == "small":
        chunks = [fields[i:i + 8] for i in range(0, max(len(fields), 1), 8)]
        lines = [f"{name:<8s}" + "".join(f"{f:<8s}" for f in chunks[0])]
        lines += ["+       " + "".join(f"{f:<8s}" for f in c) for c in chunks[1:]]
        return "\n".join(lines) + "\n"
    chunks = [fields[i:i + 4] for i in range(0, max(len(fields), 1), 4)]
    lines = []
    for i, c in enumerate(chunks):
        head = f"{name + '*':<8s}" if i == 0 else "*       "
        lines.append(head + "".join(f"{f:<16s}" for f in c))
    return "\n".join(lines) + "\n"


def cantilever_deck(fmt, extra="", prop=None):
    prop = prop if prop is not None else card(fmt, "PBARL", 1, 1, "", "BAR", "", "", "", "",
                                               "0.02", "5.-2")
    deck = ["SOL 103\nCEND\nTITLE = cantilever\nBEGIN BULK\n$ steel cantilever\n",
            card(fmt, "PARAM", "POST", -1), card(fmt, "EIGRL", 10, "", "", 6),
            card(fmt, "MAT1", 1, "2.1+11", "", ".3", "7850."), prop]
    for i, x in enumerate(COORDS):
        deck.append(card(fmt, "GRID", i + 1, "", x, "0.", "0."))
    for i in range(N_EL):
        deck.append(card(fmt, "CBAR", i + 1, 1, i + 1, i + 2, "0.", "1.", "0."))
    deck.append(card(fmt, "SPC1", 1, 123456, 1))
    deck.append(extra)
    deck.append("ENDDATA\nGARBAGE AFTER ENDDATA\n")
    return "".join(deck)


def read(deck):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BulkDataWarning)
        return fe.read_bulk(deck)


def python_cantilever(section=RECT, orientation=(0, 1, 0)):
    model = fe.FEModel(fe.Mesh.line((0, 0, 0), (1, 0, 0), N_EL))
    model.add_beams("beam", section, STEEL, orientation=orientation)
    model.fix(1, "123456")
    return model


def assert_same_matrices(a, b, rtol=1e-12):
    for Ma, Mb in zip(a.assemble(), b.assemble()):
        Ma, Mb = Ma.toarray(), Mb.toarray()
        np.testing.assert_allclose(Ma, Mb, rtol=0, atol=rtol * np.abs(Mb).max())


# --------------------------------------------------------------------------- formats

@pytest.mark.parametrize("fmt", ["small", "large", "free"])
def test_cantilever_deck_equals_python_model(fmt):
    model = read(cantilever_deck(fmt))
    ref = python_cantilever()
    np.testing.assert_array_equal(model.mesh.node_ids, ref.mesh.node_ids)
    np.testing.assert_allclose(model.mesh.nodes, ref.mesh.nodes, rtol=0, atol=1e-15)
    assert len(model.beams) == 1
    g, r = model.beams[0], ref.beams[0]
    assert g.section == RECT and g.material == STEEL
    np.testing.assert_array_equal(g.nodes, r.nodes)
    np.testing.assert_array_equal(g.orientation, r.orientation)
    assert model.fixed == ref.fixed
    np.testing.assert_allclose(model.modal(4).frequencies, ref.modal(4).frequencies,
                               rtol=1e-12)


def test_formats_give_identical_models():
    models = [read(cantilever_deck(fmt)) for fmt in ("small", "large", "free")]
    K0, M0 = models[0].assemble()
    for m in models[1:]:
        K, M = m.assemble()
        assert (K != K0).nnz == 0 and (M != M0).nnz == 0
        np.testing.assert_array_equal(m.mesh.nodes, models[0].mesh.nodes)


def test_first_frequency_matches_euler_bernoulli():
    beta_l = brentq(lambda x: np.cos(x) + 1 / np.cosh(x), 1.8, 1.95, xtol=1e-14)
    I_min = min(RECT.Iy, RECT.Iz)
    f_eb = beta_l**2 / (2 * np.pi) * np.sqrt(STEEL.E * I_min / (STEEL.rho * RECT.A))
    f1 = read(cantilever_deck("small")).modal(1).frequencies[0]
    assert abs(f1 - f_eb) / f_eb < 1e-3


def test_unknown_harmless_cards_warn():
    with pytest.warns(BulkDataWarning, match=r"PARAM \(<string>, line 6\).*EIGRL"):
        fe.read_bulk(cantilever_deck("small"))


def test_include_relative_files(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "mat.bdf").write_text(card("small", "MAT1", 1, "2.1+11", "", ".3",
                                                   "7850."))
    (tmp_path / "sub" / "props.bdf").write_text(
        "$ nested include, relative to sub/\nINCLUDE 'mat.bdf'\n"
        + card("small", "PBARL", 1, 1, "", "BAR", "", "", "", "", "0.02", "0.05"))
    deck = cantilever_deck("small", prop="INCLUDE 'sub/props.bdf'\n").replace(
        card("small", "MAT1", 1, "2.1+11", "", ".3", "7850."), "")
    (tmp_path / "main.bdf").write_text(deck)
    model = read(tmp_path / "main.bdf")
    assert model.beams[0].section == RECT and model.beams[0].material == STEEL
    (tmp_path / "sub" / "mat.bdf").write_text("MAT1    1       2.1+1.1         .3      7850.\n")
    with pytest.raises(fe.BulkDataError, match=r"sub/mat.bdf, line 1: MAT1 1: field 3 \(E\)"):
        read(tmp_path / "main.bdf")
    with pytest.raises(fe.BulkDataError, match=r"<string>, line 8: INCLUDE file .*nothere.bdf"):
        read(deck.replace("sub/props.bdf", "nothere.bdf"))  # text input: relative to cwd


def test_continuations_blank_name_and_tabs():
    small = cantilever_deck("small")
    alt = small.replace(card("small", "PBARL", 1, 1, "", "BAR", "", "", "", "", "0.02", "5.-2"),
                        "PBARL\t1\t1\t\tBAR\t\t\t\t\t+P1\n        0.02\t5.-2\n")
    alt = alt.replace(card("small", "GRID", 5, "", ".4", "0.", "0."),
                      card("large", "GRID", 5, "", ".4", "0.", "0."))
    alt = alt.replace(card("small", "GRID", 6, "", ".5", "0.", "0."),
                      card("free", "GRID", 6, "", ".5", "0.", "0."))
    assert alt != small and "GRID*" in alt and "GRID,6" in alt
    assert_same_matrices(read(alt), read(small), rtol=0)


# --------------------------------------------------------------------------- cards

def test_conm2_adds_mass_and_inertia():
    inertia = ("0.5", "0.1", "0.6", "0.2", "0.3", "0.7")  # I11 I21 I22 I31 I32 I33
    extra = card("small", "CONM2", 100, 11, "", "5.", "", "", "", "", *inertia)
    model = read(cantilever_deck("small", extra))
    _, M = model.assemble()
    ux = np.zeros(model.n_dofs)
    ux[0::6] = 1.0
    np.testing.assert_allclose(ux @ M @ ux, STEEL.rho * RECT.A * 1.0 + 5.0, rtol=1e-12)
    d = 6 * 10 + np.arange(3, 6)
    base = python_cantilever().assemble()[1].toarray()[np.ix_(d, d)]
    J = np.array([[0.5, -0.1, -0.2], [-0.1, 0.6, -0.3], [-0.2, -0.3, 0.7]])
    np.testing.assert_allclose(M.toarray()[np.ix_(d, d)] - base, J, atol=1e-14)


def test_conm2_offset_is_not_supported():
    extra = card("small", "CONM2", 100, 11, "", "5.", "0.1")
    with pytest.raises(NotImplementedError, match=r"line 33: CONM2 100: mass offset"):
        read(cantilever_deck("small", extra))


def test_pbar_equals_pbarl_bar():
    prop = card("free", "PBAR", 1, 1, repr(RECT.A), repr(RECT.Iz), repr(RECT.Iy), repr(RECT.J))
    model = read(cantilever_deck("free", prop=prop))
    s = model.beams[0].section
    assert isinstance(s, fe.GenericSection)
    assert (s.A, s.Iy, s.Iz, s.J) == (RECT.A, RECT.Iy, RECT.Iz, RECT.J)
    assert_same_matrices(model, read(cantilever_deck("free")))


@pytest.mark.filterwarnings("ignore:ignored card")
def test_pbeam_and_pbeaml_with_cbeam_and_g0():
    ref = read(cantilever_deck("small"))
    deck = cantilever_deck("small").replace("CBAR    ", "CBEAM   ")
    deck = deck.replace("0.      1.      0.", "99").replace(
        "SPC1", card("small", "GRID", 99, "", "0.", "5.", "0.") + "SPC1")
    pbeaml = card("small", "PBEAML", 1, 1, "", "BAR", "", "", "", "", "0.02", "0.05", "",
                  "YES", "1.", "0.02", "0.05")
    with pytest.warns(BulkDataWarning, match="fixed in all DOFs: \\[99\\]"):
        model = fe.read_bulk(deck.replace(card("small", "PBARL", 1, 1, "", "BAR", "", "", "",
                                               "", "0.02", "5.-2"), pbeaml))
    assert model.beams[0].section == RECT
    np.testing.assert_allclose(model.modal(4).frequencies, ref.modal(4).frequencies,
                               rtol=1e-12)
    pbeam = card("small", "PBEAM", 1, 1, "1.-3", "2.0833-7", "8.3333-8", "", "2.7e-7", "",
                 *[""] * 8, "NO", "1.")
    model = read(deck.replace(card("small", "PBARL", 1, 1, "", "BAR", "", "", "", "", "0.02",
                                   "5.-2"), pbeam))
    s = model.beams[0].section
    assert (s.A, s.Iz, s.Iy, s.J) == (1e-3, 2.0833e-7, 8.3333e-8, 2.7e-7)


@pytest.mark.parametrize("kind, dims, section, orientation", [
    ("I", ("0.1", "0.08", "0.08", "0.006", "0.01", "0.01"),
     fe.ISection(0.08, 0.1, 0.006, 0.01), (0, 0, 1)),
    ("CHAN", ("0.05", "0.1", "0.006", "0.008"), fe.CChannel(0.05, 0.1, 0.006, 0.008),
     (0, 0, 1)),
    ("BOX", ("0.04", "0.06", "0.004", "0.004"), fe.Box(0.06, 0.04, 0.004), (0, 1, 0)),
    ("TUBE", ("0.03", "0.025"), fe.Tube(2 * 0.03, 0.03 - 0.025), (0, 1, 0)),
    ("ROD", ("0.03",), fe.Tube(0.06, 0.03), (0, 1, 0)),
])
def test_pbarl_types_map_to_sections(kind, dims, section, orientation):
    """NASTRAN I and CHAN webs lie along y_elem (= v), the fmbs ones along local z: the
    Python model needs orientation x × v = (0, 0, 1)."""
    prop = card("small", "PBARL", 1, 1, "", kind, "", "", "", "", *dims)
    model = read(cantilever_deck("small", prop=prop))
    assert model.beams[0].section == section
    assert_same_matrices(model, python_cantilever(section, orientation))


def test_mat1_derives_missing_constant():
    E, G, nu = 2.1e11, 2.1e11 / 2.6, 0.3
    for fields in (("2.1+11", "", ".3"), ("2.1+11", repr(G), ""), ("", repr(G), ".3")):
        mat = card("free", "MAT1", 1, *fields, "7850.")
        deck = cantilever_deck("free").replace(
            card("free", "MAT1", 1, "2.1+11", "", ".3", "7850."), mat)
        m = read(deck).beams[0].material
        assert m.E == pytest.approx(E, rel=1e-14) and m.nu == pytest.approx(nu, rel=1e-14)
        assert m.G == pytest.approx(G, rel=1e-14)


def test_spc_and_grid_ps_equal_spc1():
    ref = read(cantilever_deck("small"))
    spc = read(cantilever_deck("small").replace("SPC1    1       123456  1",
                                                "SPC     1       1       123     0.\n"
                                                "SPC     1       1       456"))
    ps = read(cantilever_deck("small").replace("SPC1    1       123456  1", "").replace(
        "GRID    1               0.      0.      0.",
        "GRID    1               0.      0.      0.              123456"))
    thru = read(cantilever_deck("small").replace("SPC1    1       123456  1",
                                                 "SPC1    1       3       2       THRU    11"))
    assert spc.fixed == ref.fixed == ps.fixed
    assert all(thru.fixed[i] == {2} for i in range(1, 11)) and 0 not in thru.fixed


def test_wtmass_scales_mass():
    ref = read(cantilever_deck("small")).modal(2).frequencies
    f = read(cantilever_deck("small", "PARAM   WTMASS  .25\n")).modal(2).frequencies
    np.testing.assert_allclose(f, 2 * ref, rtol=1e-10)


# --------------------------------------------------------------------------- numbers

@pytest.mark.parametrize("text, value", [
    ("1.-3", 1e-3), ("7.85-9", 7.85e-9), (".5+2", 50.0), ("-.5+2", -50.0), ("1.+3", 1000.0),
    ("1.0E+3", 1e3), ("1.0e3", 1e3), ("1.E-3", 1e-3), ("-2.5D-2", -0.025), ("1.", 1.0),
    ("-.5", -0.5), ("+3.", 3.0), ("7", 7.0), ("  2.1+11 ", 2.1e11), ("0.0", 0.0),
])
def test_parse_real(text, value):
    assert parse_real(text) == value


@pytest.mark.parametrize("text", ["1.2.3", "abc", "1.2E", "--1.", "1-", "", "E5", ". 5",
                                  "nan", "inf", "1.0E+3.0"])
def test_parse_real_malformed(text):
    with pytest.raises(ValueError, match="malformed number"):
        parse_real(text)


# --------------------------------------------------------------------------- errors

def _replace(old, new):
    return lambda deck: deck.replace(old, new, 1)


ERRORS = [
    ("unknown property", _replace("CBAR    3       1", "CBAR    3       7"), fe.BulkDataError,
     r"<string>, line 24: CBAR 3: property PID = 7 is not defined"),
    ("unknown material", _replace("PBARL   1       1", "PBARL   1       4"), fe.BulkDataError,
     r"line 9: PBARL 1: material MID = 4 is not defined"),
    ("missing grid", _replace("CBAR    5       1       5       6",
                              "CBAR    5       1       5       60"), fe.BulkDataError,
     r"line 26: CBAR 5: GB = 60 is not a GRID"),
    ("malformed number", _replace("GRID    4               .3", "GRID    4               .3.1"),
     fe.BulkDataError, r"line 14: GRID 4: field 4 \(X1\): malformed number '.3.1'"),
    ("malformed integer", _replace("CBAR    2       1       2", "CBAR    2       1       2."),
     fe.BulkDataError, r"line 23: CBAR 2: field 4 \(GA\): expected an integer"),
    ("duplicate grid", _replace("GRID    5   ", "GRID    4   "), fe.BulkDataError,
     r"line 15: GRID 4: duplicate GRID id 4 \(first defined at <string>, line 14\)"),
    ("duplicate element", _replace("CBAR    6   ", "CBAR    5   "), fe.BulkDataError,
     r"line 27: CBAR 5: duplicate element id 5"),
    ("grid CP", _replace("GRID    3               .2", "GRID    3       2       .2"),
     NotImplementedError, r"line 13: GRID 3: CP = 2: coordinate systems"),
    ("CQUAD4", lambda d: d.replace("SPC1", "CQUAD4  1       1       1       2       3       4\n"
                                   "SPC1"),
     NotImplementedError, r"line 32: card CQUAD4 is not supported"),
    ("RBE2", lambda d: d.replace("SPC1", "RBE2,1,1,123456,2\nSPC1"), NotImplementedError,
     r"line 32: card RBE2 is not supported"),
    ("parallel orientation", _replace("CBAR    4       1       4       5       0.      1.",
                                      "CBAR    4       1       4       5       1.      0."),
     fe.BulkDataError, r"line 25: CBAR 4: orientation vector .* parallel"),
    ("MAT1 E only", _replace("2.1+11          .3 ", "2.1+11             "), fe.BulkDataError,
     r"line 8: MAT1 1: two of E, G and NU"),
    ("SPC1 missing grid", _replace("SPC1    1       123456  1", "SPC1    1       123456  12"),
     fe.BulkDataError, r"line 32: SPC1 1: GRID 12 is not defined"),
    ("bad components", _replace("SPC1    1       123456", "SPC1    1       1237  "),
     fe.BulkDataError, r"line 32: SPC1 1: field 3 \(C\): components must be digits 1-6"),
    ("I unsymmetric", _replace("BAR" + " " * 37 + "\n+       0.02    5.-2",
                               "I\n"
                               "+       .1      .08     .07     .006    .01     .01"),
     NotImplementedError, r"line 9: PBARL 1: only doubly symmetric I"),
    ("BOX walls", _replace("BAR" + " " * 37 + "\n+       0.02    5.-2",
                           "BOX\n+       .04     .06     .004    .005"),
     NotImplementedError, r"line 9: PBARL 1: BOX with different wall thicknesses"),
    ("tapered PBEAML", lambda d: d.replace("CBAR    ", "CBEAM   ").replace(
        "PBARL   1       1               BAR" + " " * 37 + "\n+       0.02    5.-2",
        "PBEAML  1       1               BAR\n+       .02     .05             YES     1.      "
        ".02     .06"),
     NotImplementedError, r"line 10: PBEAML 1: tapered PBEAML \(DIM2 = 0.06"),
    ("CBAR with PBEAM", _replace("PBARL   1       1               BAR" + " " * 37
                                 + "\n+       0.02    5.-2",
                                 "PBEAM   1       1       1.-3    2.-7    8.-8            3.-7"),
     fe.BulkDataError, r"line 21: CBAR 1: PID 1 is a PBEAM \(<string>, line 9\)"),
    ("missing orientation", _replace("CBAR    4       1       4       5       0.      1.      0.",
                                     "CBAR    4       1       4       5"),
     fe.BulkDataError, r"line 25: CBAR 4: orientation vector X1-X3 or G0"),
    ("free field too long", _replace("GRID    7               .6      0.      0.",
                                     "GRID,7,,.6,0.,0.,,,,,,1"),
     fe.BulkDataError, r"line 17: free-field line has more than 8 data fields"),
    ("PBAR without J", _replace("PBARL   1       1               BAR" + " " * 37
                                + "\n+       0.02    5.-2",
                                "PBAR    1       1       1.-3    2.-7    8.-8"),
     fe.BulkDataError, r"line 9: PBAR 1: `J` must be finite and > 0"),
    ("orphan continuation", lambda d: d.replace("BEGIN BULK\n", "BEGIN BULK\n+       1.\n"),
     fe.BulkDataError, r"line 5: continuation line with no card before it"),
]


@pytest.mark.parametrize("edit, exc, pattern", [e[1:] for e in ERRORS],
                         ids=[e[0] for e in ERRORS])
def test_error_messages_name_the_line(edit, exc, pattern):
    deck = cantilever_deck("small")
    edited = edit(deck)
    assert edited != deck
    with pytest.raises(exc, match=pattern):
        read(edited)
