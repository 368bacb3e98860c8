"""A batch of hypothetical tyres (factors as arrays) is checked all at once on arrays, and refused
exactly as tyre-by-tyre checking refuses it: the same reason, naming the first tyre that fails
(issue 17's sweeps make 1000-tyre batches; the per-tyre loop cost ~0.75 s each)."""

import numpy as np
import pytest

import tyre
from tyre import coefficients

# one factor per failure mode of tyre.coefficients.check (found by scanning the variants)
FAILING = [("cornering_stiffness", 0.05),     # the side-force peak beyond sideways sliding
           ("longitudinal_stiffness", 0.05),  # the brake-force peak beyond lock
           ("load_sensitivity", 20.0),        # D < 0 at the top of the load range
           ("shape", 0.05),                   # C <= 1
           ("curvature", 5.0),                # E > 1
           ("side_force.a12", 5.0),           # BCD < 0 at the largest camber
           ("aligning_torque.a7", 5.0),       # E > 1 of the aligning torque
           ("brake_force.a5", 5.0)]           # the brake-force peak beyond lock at high load


@pytest.fixture(scope="module")
def paper():
    return tyre.load("bakker1987")


@pytest.mark.parametrize("quantity, factor", FAILING)
def test_a_failing_tyre_in_a_batch_is_named_with_the_scalar_reason(paper, quantity, factor):
    with pytest.raises(tyre.TyreError) as single:
        paper.variant(**{quantity: factor})
    reason = str(single.value).split(f"of {paper.name}: ")[-1]
    factors = np.array([1.0, 1.1, factor, 0.9, factor])
    with pytest.raises(tyre.TyreError) as batch:
        paper.variant(**{quantity: factors})
    message = str(batch.value)
    assert "(tyre 2 of the batch)" in message and "\n" not in message
    assert reason.split(";")[0] in message


def test_a_sound_batch_is_checked_once_not_per_tyre(paper, monkeypatch):
    calls = []
    original = coefficients.check
    monkeypatch.setattr(coefficients, "check", lambda c, where="": (calls.append(where),
                                                                     original(c, where))[1])
    f = np.linspace(0.8, 1.2, 1000)
    batch = paper.variant(cornering_stiffness=f, peak=f[::-1])
    assert batch.batch_size == 1000
    assert len(calls) == 1                       # the first tyre: the fields all tyres share
    # and the batch is what the per-tyre variants are
    for i in (0, 517, 999):
        one = paper.variant(cornering_stiffness=f[i], peak=f[::-1][i])
        assert float(one.fy0(0.05, 4000.0)) == pytest.approx(
            float(np.asarray(batch.fy0(0.05, 4000.0))[i]), rel=1e-12)


# ------------------------------------------------------------------ .tir variants (MF 6.x)

def test_an_unphysical_tir_variant_is_refused_in_one_line():
    t = tyre.load("MagicFormula61_Parameters")
    # LFZO x0.0037 (a factor the sweep validation allows) made |Fy| 8 x the tyre's own peak
    with pytest.raises(tyre.TyreError, match=r"variant LFZO x0\.0037 of MagicFormula61_Parameters:"
                                             r" longitudinal friction mux \(4\.E13\) = -0\.23"
                                             r"\d* at Fz = 338 N") as error:
        t.variant(LFZO=0.0037)
    assert "\n" not in str(error.value)
    with pytest.raises(tyre.TyreError, match=r"\(tyre 2 of the batch\)"):
        t.variant(LFZO=np.array([1.0, 1.1, 0.0037]))
    # sound variants pass, a 1000-tyre batch at once; a file's own flaw is not blamed on them
    assert t.variant(peak=np.linspace(0.8, 1.2, 1000)).batch_size == 1000
    assert t.variant(cornering_stiffness=1.2, LMUY=0.9) is not None
    fsae = tyre.load("FSAE_Defaults")       # its own Kxk turns negative above 1.66 kN
    assert tyre.mf6.physical_violation(fsae.coefficients) is not None
    assert fsae.variant(cornering_stiffness=1.1) is not None
