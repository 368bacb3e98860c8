"""MF 5.2/6.1/6.2 steady state (tyre.mf6, tyre.mf6_tyre): published reference values, closed forms
of the equations, symmetry, clamping, backends.

Reference values (``REFERENCE_61``, ``REFERENCE_52``): outputs of MFeval (M. Furlan Tassara's
evaluator of MF 5.2/6.1/6.2, whose sample files ship in tyre/data) as computed by its Julia port
MFeval.jl (github.com/matheusft/MFeval_julia, validated bit-for-bit against the MATLAB original in
its IMPLEMENTATION_EQUIVALENCE_REPORT.md), published as the fixtures
fixtures/mfeval/MagicFormula61_Parameters.json, ..._62_... and ..._52_... of
github.com/robertscholz22/autonomousim (generator tools/gen_mfeval_fixtures.jl, useMode 221: no
input limits, alpha* = tan(alpha), gamma* = sin(gamma), no turn slip), for the sample files
MagicFormula61/62/52_Parameters.tir. Points that exercise combined slip, camber (for 6.2 up to
55 deg) and pressure were copied here unchanged. They are in
the file's axes (ISO-W), so they are compared with the file-axis functions of tyre.mf6.
"""

from __future__ import annotations

import math
import warnings

import casadi as ca
import numpy as np
import pytest

import tyre
from tyre import mf6
from tyre.mf6_tyre import RangeWarning

SAMPLES = ("MagicFormula61_Parameters", "MagicFormula62_Parameters", "MagicFormula52_Parameters",
           "PacejkaBook_Defaults", "FSAE_Defaults")

# fz [N], kappa, alpha_W [rad], gamma_W [rad], vx [m/s], pressure [Pa] | Fx, Fy [N], Mx, My, Mz [N m],
# Kxk [N], Kya [N/rad], mux, muy, t [m], Mzr [N m], Re [m], omega [rad/s]
REFERENCE_61 = [
    (11467.336565736936, -0.003474120845512968, -0.1308848743268327, 0.0, 29.89397019201968, 244866.79844084816, -406.9555777074839, 10719.221444551993, 59.735494343745685, -47.6570769898809, -69.87503621206254, 467163.71052055445, -183690.92446703097, 1.0840548710686109, 0.9105432548811777, 0.006602358213551456, 0.9174626914303133, 0.38398680747831754, 77.58108962844784),
    (6618.9109566382795, -0.12920491108431875, -0.12949876726104184, 0.09163058720140974, 5.993254891803781, 231912.70408183994, -4076.1005414641195, 3277.792427495051, -248.70034559111576, -27.798787863748984, 20.942677931909632, 238857.61998534342, -133860.66628489998, 1.1507394678697926, 0.9782875486823792, -0.0062741375132750535, -1.0714044631150301, 0.3844008913309288, 13.576703499133068),
    (5712.722774154574, 0.2938382295024104, 0.2612852215047355, -0.051512135042984845, 12.788835606661006, 251924.83961255327, 3991.1721848677344, -3090.2281681567824, 161.6402871277343, -24.144259429036804, -21.176366093393185, 184848.16600362983, -120479.72149143388, 1.177169510430145, 1.01883059829087, -0.006945108170639685, 0.4609207020277666, 0.38568479991194143, 42.90209109225523),
    (7454.28558401107, 0.0, 0.0, 0.05560989744291414, 9.317625406650464, 236675.42934972802, 50.06494302571261, -528.989642685538, -132.97892360807842, -30.75575756342711, -24.580882326761188, 273461.0412248242, -150329.6045097146, 1.144656155852301, 0.9775512506262187, 0.037181908148106985, -28.18232618641732, 0.38429728488078885, 24.24587883709303),
    (5146.747745266275, 0.0, -0.3296546766109882, 0.0, 7.2553744092241885, 238740.52990943505, 3.027997543885756, 4776.866982986204, -86.10085252027179, -22.256294549197317, 18.390206293889367, 169915.5474042849, -116573.23781179752, 1.1866981363746016, 1.0308805352141412, -0.0038408853723309933, 0.042807773366771565, 0.3853241455495738, 18.82927528165824),
    (6992.100652288572, 0.22575921850440073, -0.1386108945364557, 0.09415126866338062, 32.350949017650905, 211885.48007947812, 5558.493162069981, 2734.849117983546, -248.84520606395427, -33.80283227114116, 24.394220298631165, 275509.55898831086, -144691.88188140426, 1.1324547632916373, 0.9603911258819294, -0.008693384189961462, -0.5861654841389127, 0.38487758114760484, 103.03139472946265),
    (10028.661167645569, -0.3240601939090312, -0.044206132214613184, 0.013933371547829587, 31.037765889383465, 268719.1234516478, -8932.680148068985, 1915.1120816611387, -62.082635557928164, -41.32466182042348, 21.048349487799474, 360861.9401597339, -174031.25384631837, 1.1079741903438494, 0.9468505834526296, -0.010534289067554558, 0.07177441293454749, 0.3848571566096068, 54.512852616777984),
    (2398.0409704102703, -0.3976686949983711, 0.052650841975434425, -0.024205951405445125, 7.272227079820031, 282331.23148473393, -2501.132753829347, -563.6678255158375, 28.209593517201558, -10.8745882565181, -0.9948785851252939, 59152.04186266348, -51755.36990913032, 1.2292427163577428, 1.1006469594480663, -0.0020946865434166217, 0.21080217873206536, 0.38820074844288416, 11.283569248194247),
]
# MagicFormula62_Parameters.json, points 683-: large camber (up to 55 deg), nominal pressure
REFERENCE_62 = [
    (8312.689799097965, 0.1288538636957223, 0.005977161104183509, -0.7967270904809769, 28.86815238699932, 260000.0, 2234.5054381714344, 2062.068662479291, 478.6325402371276, -35.142671305895895, 38.40769394819666, 290493.7841150864, -25718.69910715383, 0.45748574542032544, -0.27002430167028935, 0.12347519665464363, 1.3100088504832519, 0.3856953397104502, 84.49136405068336),
    (3383.1253831538015, 0.0, -0.1208453365241743, -0.6115911509348291, 26.508490858080425, 260000.0, 2.816106585524348, 1318.5895055177864, 385.87638443477863, -16.1266329027066, -139.080908713286, 94931.68836057278, -14894.085386304681, 0.7895137569657052, 0.1904429783452951, 0.03342096522837233, -15.53035474686797, 0.38753789993263893, 68.40231849000905),
    (12148.67949435968, -0.009872062517450545, 0.03166407464915795, 0.5761284458550753, 20.50567518346277, 260000.0, -615.1523438250522, -3418.3961688980976, -1586.8957669971023, -46.43810879229578, 171.23062408511822, 478940.53433206887, -57162.145155517945, 0.738319978204756, 0.23409302025074538, 0.10642825896208996, -123.57913616410643, 0.38390737653794077, 52.885782136268894),
    (6199.59495077593, -0.08602444221079256, 0.14764484006509493, 0.32341021132779374, 17.498691313138337, 260000.0, -808.9866889953116, -1800.8166007049422, -632.3509324418684, -25.926300283820048, 46.43861106423676, 199369.35311846752, -60305.029467987115, 1.0568520524170937, 0.7623924297505638, 0.02123528370536834, 3.03351570038411, 0.3857097239625906, 41.464798940507),
    (12076.06862902, 0.0, -0.0722034728025133, -0.9298397409873032, 29.83127371353057, 260000.0, 45.79773015627251, 13231.088519105624, 2354.3941984831167, -48.596781320341606, -2455.254358160502, 475134.43131743936, -30906.708489436733, 0.19975801077818872, -0.5455272770090098, 0.25296818801991533, 77.53808222156425, 0.3843738823790576, 77.61004345300223),
    (6274.543208254837, 0.16024527069009356, 0.024559141188707063, 0.6795228725779578, 26.5499906261008, 260000.0, 1244.4531040929512, -479.38245365292414, -558.6786314588421, -27.2692385965147, 47.62994796565541, 202425.66255131684, -23926.013839191288, 0.6618457847953064, 0.014670104290919719, 0.05598956002192734, 0.17629066604113294, 0.3863203245934588, 79.73823560388564),
]
REFERENCE_52 = [
    (15992.79050724503, -0.003474120845512968, -0.1308848743268327, 0.0, 15.634653396398502, 1.0, -305.09082616840846, 9974.798911433916, 152.36627170070582, -63.971162028980125, -224.85045079506057, 357023.41977678356, -116980.22689608108, 0.8455216267682006, 0.6660578477400861, 0.02086464103713809, -17.022887534263692, 0.38934062415667203, 40.017238773553004),
    (14385.53651787587, 0.0, 0.0, 0.08263053012883335, 9.98166115537015, 1.0, 317.6345827132518, -1239.9957458011634, -324.13889459414014, -57.54214607150349, -18.124562220615765, 299041.1361829897, -97919.85742568428, 0.9063661294412219, 0.7394787416495289, 0.04516398082784608, -78.80503847909759, 0.38962639271054517, 25.618544693366193),
    (9577.109332307473, 0.021105166087451475, -0.1645230509134362, -0.049139866333533226, 27.20356458236336, 1.0, 1284.5385985874866, 7606.37685197995, 180.42836859330544, -38.30843732922989, -87.34126009449622, 160839.57505302547, -68919.24862895296, 0.9027535293674911, 0.8372470250295875, 0.010437545536442149, 9.526593182405124, 0.3905661695680114, 71.1216241841135),
    (10030.447201756499, 0.46192411962827784, 0.10282483350577985, -0.04675956253452634, 8.28072729037936, 1.0, 8214.011797122937, -1239.9950219699892, 87.44562821092049, -40.121788807026, -89.00574016060158, 171875.30979474165, -72227.5487842947, 0.8982104934820331, 0.824643633944083, -0.022182585492624522, 2.3994092988659252, 0.3904689549026422, 31.003220107186515),
    (3016.0111286346937, 0.0, -0.2319734054157165, 0.09283326616060555, 9.86132773177724, 1.0, 24.278998784711487, 2917.3321861975446, -61.85847219877005, -12.064044514538775, 2.1425956596624927, 37859.42840065837, -21104.211389002434, 0.9932006757948849, 1.043766943111617, -0.0016628550481225812, -3.8159493325678917, 0.39287244420149514, 25.10058385952769),
]
FIELDS = ("longitudinal_force_n", "lateral_force_n", "overturning_moment_nm",
          "rolling_resistance_moment_nm", "aligning_torque_nm", "longitudinal_slip_stiffness_n",
          "cornering_stiffness_n_per_rad", "longitudinal_friction", "lateral_friction",
          "pneumatic_trail_m", "residual_torque_nm")


@pytest.fixture(scope="module")
def tyres():
    return {name: tyre.load(name) for name in SAMPLES}


@pytest.mark.parametrize("name, table", [("MagicFormula61_Parameters", REFERENCE_61),
                                         ("MagicFormula62_Parameters", REFERENCE_62),
                                         ("MagicFormula52_Parameters", REFERENCE_52)])
def test_matches_mfeval_reference_values(name, table, tyres):
    p = tyres[name].coefficients
    rows = np.array(table)
    fz, kappa, alpha, gamma, vx, pressure = rows[:, :6].T
    ref = dict(zip(FIELDS + ("Re", "omega"), rows[:, 6:].T))
    out = mf6.steady_state(p, kappa, alpha, fz, gamma, pressure, vx, ranges="extrapolate")
    for field in FIELDS:
        ours = getattr(out, field)
        if field in ("pneumatic_trail_m", "aligning_torque_nm"):
            continue
        np.testing.assert_allclose(ours, ref[field], rtol=1e-9, atol=1e-9, err_msg=field)
    # MFeval takes cos(alpha') = V_cx/(V_c + 1e-6) (eq. 4.E6a); the exact steady state has
    # V_cx/V_c. With that factor the trail agrees to rounding, and Mz to ~1e-7 of itself.
    vc = vx * np.sqrt(1.0 + np.tan(alpha) ** 2)
    np.testing.assert_allclose(out.pneumatic_trail_m * vc / (vc + 1e-6), ref["pneumatic_trail_m"],
                               rtol=1e-11)
    np.testing.assert_allclose(out.aligning_torque_nm, ref["aligning_torque_nm"], rtol=5e-6,
                               atol=1e-5)
    # effective rolling radius at MFeval's spin rate, and that spin rate from kappa and vx
    np.testing.assert_allclose(mf6.effective_rolling_radius(p, fz, ref["omega"], pressure),
                               ref["Re"], rtol=1e-14)
    np.testing.assert_allclose(mf6.angular_speed(p, kappa, fz, vx, pressure), ref["omega"],
                               rtol=1e-10)


# contact length 2a from the same fixtures (fields fz, pressure, two_a of the points above)
CONTACT_LENGTH_REFERENCE = [
    ("MagicFormula61_Parameters", 11467.336565736936, 244866.79844084816, 0.2109183303484843),
    ("MagicFormula61_Parameters", 6618.9109566382795, 231912.70408183994, 0.1532197588320627),
    ("MagicFormula61_Parameters", 5712.722774154574, 251924.83961255327, 0.13373605514058348),
    ("MagicFormula52_Parameters", 15992.79050724503, 1.0, 0.2098259966721576),
    ("MagicFormula52_Parameters", 14385.53651787587, 1.0, 0.19643852710416979),
    ("MagicFormula52_Parameters", 9577.109332307473, 1.0, 0.15319787960034778),
    ("MagicFormula62_Parameters", 8312.689799097965, 260000.0, 0.16599586204119793),
    ("MagicFormula62_Parameters", 12076.06862902, 260000.0, 0.21078101082106623),
]


@pytest.mark.parametrize("name, fz, pressure, two_a", CONTACT_LENGTH_REFERENCE)
def test_contact_length_matches_mfeval(name, fz, pressure, two_a, tyres):
    a, b = mf6.contact_patch(tyres[name].coefficients, fz, pressure)
    assert 2 * a == pytest.approx(two_a, rel=1e-14)
    assert 0.0 < b < tyres[name].coefficients.WIDTH


def test_project_signs_are_the_file_angles_negated(tyres):
    """Project alpha, gamma = -(ISO-W alpha, gamma of the file); forces/moments unchanged."""
    t = tyres["MagicFormula61_Parameters"]
    kappa, alpha, fz, gamma = -0.04, 0.07, 5000.0, 0.03
    ours = t.forces(kappa, alpha, fz, gamma)
    iso = mf6.forces(t.coefficients, kappa, -alpha, fz, -gamma, t.pressure_pa)
    assert ours == iso
    for name, tt in tyres.items():
        fz0 = tt.coefficients.FNOMIN
        assert tt.fy0(0.05, fz0) > 0.0, name                  # alpha > 0 -> Fy > 0
        assert tt.fx0(-0.05, fz0) < 0.0, name                 # braking -> Fx < 0
        assert tt.mz0(0.02, fz0) < 0.0, name                  # Mz = -t Fy, t > 0 at small slip
    # camber towards +y (gamma > 0) pushes towards +y (camber thrust), as for the 1987 tyre
    book = tyres["PacejkaBook_Defaults"]
    assert book.fy0(0.0, 4000.0, 0.05) > 0.0


# ------------------------------------------------------------------ closed forms (book tyre)

def test_book_tyre_closed_forms(tyres):
    """PacejkaBook_Defaults (Pacejka 2012, App. 3: 205/60R15, FNOMIN 4000 N) at Fz = Fz0: all
    shifts, curvatures and pressure terms are zero, so (4.E25) gives
    Kya = PKY1 Fz0 sin(PKY4 atan(1/PKY2)) = -15 * 4000 * sin(2 atan(1/2)) = -48 000 N/rad
    (sin(2 atan(1/2)) = 0.8), (4.E15) Kxk = PKX1 Fz0 = 64 000 N, (4.E22) Dy = PDY1 Fz0 = 4000 N,
    (4.E12) Dx = PDX1 Fz0 = 4000 N, (4.E30) Kyg0 = PKY6 Fz0 = -4000 N/rad."""
    t = tyres["PacejkaBook_Defaults"]
    fz0, h = 4000.0, 1e-6
    slope_y = (t.fy0(h, fz0) - t.fy0(-h, fz0)) / (2 * h)
    assert slope_y == pytest.approx(48000.0, rel=1e-9)
    assert t.cornering_stiffness(fz0) == pytest.approx(48000.0, rel=1e-14)
    slope_x = (t.fx0(h, fz0) - t.fx0(-h, fz0)) / (2 * h)
    assert slope_x == pytest.approx(64000.0, rel=1e-9)
    alpha = np.linspace(0.0, 0.6, 60001)
    assert t.fy0(alpha, fz0).max() == pytest.approx(4000.0, rel=1e-9)    # peak D = mu Fz
    kappa = np.linspace(0.0, 0.6, 60001)
    assert t.fx0(kappa, fz0).max() == pytest.approx(4000.0, rel=1e-9)
    # odd symmetry without shifts or camber
    a = np.linspace(-0.5, 0.5, 11)
    np.testing.assert_allclose(t.fy0(a, fz0), -t.fy0(-a, fz0), atol=1e-9)
    np.testing.assert_allclose(t.mz0(a, fz0), -t.mz0(-a, fz0), atol=1e-9)
    # camber stiffness: dFy/dgamma at alpha = 0 is -Kyg0 (project sign) = +4000 N/rad
    camber_slope = (t.fy0(0.0, fz0, h) - t.fy0(0.0, fz0, -h)) / (2 * h)
    assert camber_slope == pytest.approx(4000.0, rel=1e-6)


@pytest.mark.parametrize("name", SAMPLES)
def test_cornering_stiffness_and_peak_closed_forms(name, tyres):
    """Kya (4.E25) is the slope of Fy0 at its shifted origin; Dy + SVy... via the file values."""
    t = tyres[name].with_ranges("extrapolate")
    p = t.coefficients
    fz = 0.8 * p.FNOMIN
    fz0 = p.LFZO * p.FNOMIN
    dfz = (fz - fz0) / fz0
    dpi = 0.0 if p.version == "5.2" else (t.pressure_pa - p.NOMPRES) / p.NOMPRES
    kya = (p.PKY1 * fz0 * (1 + p.PPY1 * dpi)
           * math.sin(p.PKY4 * math.atan(fz / fz0 / (p.PKY2 * (1 + p.PPY2 * dpi)))) * p.LKY)
    shy = (p.PHY1 + p.PHY2 * dfz) * p.LHY                    # eq. (4.E27) at gamma = 0
    svy = fz * (p.PVY1 + p.PVY2 * dfz) * p.LVY * p.LMUY      # eq. (4.E29) at gamma = 0
    # Fy0 at alpha_W = -SHy (tan alpha_W = -SHy) is SVy; project alpha = -alpha_W
    alpha0 = math.atan(-shy)
    assert t.fy0(-alpha0, fz) == pytest.approx(svy, abs=1e-9 * fz)
    h = 1e-6
    slope = (t.fy0(-math.atan(h - shy), fz) - t.fy0(-math.atan(-h - shy), fz)) / (2 * h)
    assert slope == pytest.approx(kya, rel=1e-6)
    assert t.cornering_stiffness(fz) == pytest.approx(-kya, rel=1e-14)


@pytest.mark.parametrize("name", SAMPLES)
def test_combined_equals_pure_at_zero_slip(name, tyres):
    t = tyres[name].with_ranges("extrapolate")
    fz = 0.9 * t.coefficients.FNOMIN
    alpha = np.linspace(-0.3, 0.3, 13)
    kappa = np.linspace(-0.3, 0.3, 13)
    gamma = 0.02
    fx, fy, _ = t.forces(0.0, alpha, fz, gamma)
    np.testing.assert_array_equal(fy, t.fy0(alpha, fz, gamma))          # Gyk = 1, SVyk = 0
    fx, fy, _ = t.forces(kappa, 0.0, fz, 0.0)
    np.testing.assert_array_equal(fx, t.fx0(kappa, fz))                  # Gxa = 1


def test_mf62_forces_equal_mf61_and_its_loaded_radius(tyres):
    """The 6.2 sample is the 6.1 sample plus vertical terms: the same forces; the 6.2 loaded
    radius reduces to the 6.1 closed form when Q_FCY2, Q_CAM1-3, Q_FYS1-3 are zero."""
    t61, t62 = tyres["MagicFormula61_Parameters"], tyres["MagicFormula62_Parameters"]
    args = (np.array([-0.2, 0.0, 0.1]), np.array([0.1, -0.05, 0.0]), 6000.0,
            np.array([0.05, 0.0, -0.03]))
    for a, b in zip(t61.forces(*args), t62.forces(*args)):
        np.testing.assert_array_equal(a, b)
    p62 = t62.coefficients
    stripped = p62.replace(Q_FCY2=0.0, Q_CAM1=0.0, Q_CAM2=0.0, Q_CAM3=0.0, Q_FYS1=0.0,
                           Q_FYS2=0.0, Q_FYS3=0.0)
    fz, fx, fy, gamma, omega = 6000.0, 1500.0, -2500.0, 0.04, 50.0
    rl_62 = mf6.loaded_radius(stripped, fz, fx, fy, gamma, omega)
    rl_61 = mf6.loaded_radius(t61.coefficients, fz, fx, fy, gamma, omega)
    assert rl_62 == pytest.approx(rl_61, rel=1e-12)
    # the 6.1 closed form solves Fz(rho) = fz (paper eqs. 2-4)
    p = t61.coefficients
    rho = mf6.free_radius(p, omega) - rl_61
    x = rho / p.UNLOADED_RADIUS
    q_fz1 = math.sqrt((p.VERTICAL_STIFFNESS * p.UNLOADED_RADIUS / p.FNOMIN) ** 2 - 4 * p.Q_FZ2)
    fz_back = ((1 + p.Q_V2 * p.UNLOADED_RADIUS / p.LONGVL * omega - (p.Q_FCX * fx / p.FNOMIN) ** 2
                - (p.Q_FCY * fy / p.FNOMIN) ** 2) * (q_fz1 * x + p.Q_FZ2 * x * x) * p.FNOMIN)
    assert fz_back == pytest.approx(fz, rel=1e-12)
    # the full 6.2 radius: the residual of its implicit equation vanishes, and camber matters
    rl = mf6.loaded_radius(p62, fz, fx, fy, gamma, omega)
    assert rl != pytest.approx(rl_61, rel=1e-6)
    rl2 = mf6.loaded_radius(p62, fz, fx, fy, gamma, omega, iterations=60)
    assert rl == pytest.approx(rl2, rel=1e-13)


# ------------------------------------------------------------------ variants, pressure

def test_variants_through_scaling_factors(tyres):
    t = tyres["MagicFormula61_Parameters"].with_ranges("extrapolate")
    fz = 5000.0
    v = t.variant(cornering_stiffness=1.15)
    assert v.coefficients.LKY == pytest.approx(1.15)
    assert v.cornering_stiffness(fz) == pytest.approx(1.15 * t.cornering_stiffness(fz), rel=1e-14)
    w = t.variant(peak=0.9)
    # mu scales, the cornering stiffness Kya does not
    s, sw = t.steady_state(0.0, 0.0, fz), w.steady_state(0.0, 0.0, fz)
    assert sw.lateral_friction == pytest.approx(0.9 * s.lateral_friction, rel=1e-14)
    assert sw.longitudinal_friction == pytest.approx(0.9 * s.longitudinal_friction, rel=1e-14)
    assert w.cornering_stiffness(fz) == pytest.approx(t.cornering_stiffness(fz), rel=1e-14)
    # a batch of variants broadcasts like M separate tyres
    factors = np.array([0.8, 1.0, 1.3])
    batch = t.variant(cornering_stiffness=factors, side_force_peak=factors[::-1])
    fy_batch = batch.forces(-0.02, 0.05, fz, 0.01)[1]
    singles = [t.variant(cornering_stiffness=a, side_force_peak=b).forces(-0.02, 0.05, fz, 0.01)[1]
               for a, b in zip(factors, factors[::-1])]
    np.testing.assert_allclose(fy_batch, singles, rtol=1e-14)
    with pytest.raises(tyre.TyreError, match="no separate lambda"):
        t.variant(aligning_stiffness=1.1)
    with pytest.raises(tyre.TyreError, match="expected a finite factor"):
        t.variant(peak=-1.0)


def test_pressure_enters_the_cornering_stiffness_as_4E25(tyres):
    t = tyres["MagicFormula61_Parameters"].with_ranges("extrapolate")
    p = t.coefficients
    fz = p.FNOMIN
    high = t.with_pressure(1.2 * p.NOMPRES)
    dpi = 0.2
    expected = ((1 + p.PPY1 * dpi) * math.sin(p.PKY4 * math.atan(1 / (p.PKY2 * (1 + p.PPY2 * dpi))))
                / math.sin(p.PKY4 * math.atan(1 / p.PKY2)))
    ratio = high.cornering_stiffness(fz) / t.cornering_stiffness(fz)
    assert ratio == pytest.approx(expected, rel=1e-13)
    with pytest.raises(tyre.TyreError, match="MF 5.2 has no inflation pressure"):
        tyres["MagicFormula52_Parameters"].with_pressure(2e5)


# ------------------------------------------------------------------ validity ranges

def test_clamping_is_the_published_one_and_reported(tyres):
    t = tyres["MagicFormula61_Parameters"]          # ALPMIN/ALPMAX = -/+0.96, FZMAX 18000
    with pytest.warns(RangeWarning, match=r"slip angle alpha = 1\.2 rad .* \[-0\.96, 0\.96\]"):
        beyond = t.forces(0.0, 1.2, 5000.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        at_limit = t.forces(0.0, 0.96, 5000.0)
    assert beyond == at_limit
    with pytest.warns(RangeWarning, match="wheel load"):
        assert t.forces(-0.1, 0.1, 25000.0) == t.forces(-0.1, 0.1, 18000.0)
    assert t.out_of_range(kappa=1.5, alpha=0.1, fz=5000.0) != []
    assert t.out_of_range(kappa=0.1, alpha=0.1, fz=5000.0) == []
    strict = t.with_ranges("raise")
    with pytest.raises(tyre.TyreError, match=r"slip ratio kappa = 1\.5 .* validity range"):
        strict.forces(1.5, 0.0, 5000.0)
    free = t.with_ranges("extrapolate")
    assert free.forces(0.0, 1.2, 5000.0) != at_limit
    # lifted wheel: zero force and torque in every mode
    for mode in ("clamp", "raise", "extrapolate"):
        np.testing.assert_array_equal(t.with_ranges(mode).forces(-0.1, 0.1, np.array([0.0, -50.0]), 0.02),
                                      np.zeros((3, 2)))
    with pytest.raises(tyre.TyreError, match="slip angle alpha"):
        t.forces(0.0, 1.6, 5000.0)                        # |alpha| >= 90 deg is never valid
    with pytest.raises(tyre.TyreError, match="wheel load fz contains .*nan"):
        t.forces(0.0, 0.0, np.array([1.0, math.nan]))


def test_low_load_treatment_of_mz(tyres):
    """Clamp mode: a positive load below FZMIN counts as FZMIN in Dt and Dr (MFeval)."""
    t = tyres["MagicFormula52_Parameters"]          # FZMIN = 100 N
    assert t.coefficients.FZMIN == 100.0
    low = mf6.steady_state(t.coefficients, 0.0, 0.05, 50.0, 0.0)
    at = mf6.steady_state(t.coefficients, 0.0, 0.05, 50.0, 0.0, ranges="extrapolate")
    assert low.residual_torque_nm != at.residual_torque_nm
    assert low.lateral_force_n == at.lateral_force_n


# ------------------------------------------------------------------ backends

@pytest.mark.parametrize("name", ["MagicFormula61_Parameters", "MagicFormula62_Parameters",
                                  "MagicFormula52_Parameters"])
def test_casadi_agrees_with_numpy_and_jacobian_with_differences(name, tyres):
    t = tyres[name]
    rng = np.random.default_rng(8)
    n = 25
    fz0 = t.coefficients.FNOMIN
    kappa = rng.uniform(-0.3, 0.3, n)
    alpha = rng.uniform(-0.3, 0.3, n)
    fz = rng.uniform(0.3, 1.6, n) * fz0
    gamma = rng.uniform(-0.08, 0.08, n)
    x = ca.SX.sym("x", 4)
    f = ca.Function("f", [x], [ca.vertcat(*t.forces(x[0], x[1], x[2], x[3]))])
    jac = ca.Function("j", [x], [ca.jacobian(ca.vertcat(*t.forces(x[0], x[1], x[2], x[3])), x)])
    numeric = np.array(t.forces(kappa, alpha, fz, gamma))
    for i in range(n):
        point = np.array([kappa[i], alpha[i], fz[i], gamma[i]])
        symbolic = np.array(f(point)).ravel()
        np.testing.assert_allclose(symbolic, numeric[:, i], rtol=1e-12, atol=1e-9)
        # floats (the math backend) agree too
        floats = t.forces(float(kappa[i]), float(alpha[i]), float(fz[i]), float(gamma[i]))
        np.testing.assert_allclose(floats, numeric[:, i], rtol=1e-12, atol=1e-9)
        J = np.array(jac(point))
        steps = np.array([1e-6, 1e-6, 1e-3, 1e-6])
        for k in range(4):
            dp = np.zeros(4)
            dp[k] = steps[k]
            fd = (np.array(f(point + dp)).ravel() - np.array(f(point - dp)).ravel()) / (2 * steps[k])
            np.testing.assert_allclose(J[:, k], fd, rtol=1e-5, atol=1e-4 * (1 + np.abs(fd).max()))


@pytest.mark.parametrize("mode", ["clamp", "extrapolate"])
@pytest.mark.parametrize("name", SAMPLES)
def test_finite_over_the_whole_input_domain(name, mode, tyres):
    """Wheel lock, slip angles near 90 deg, loads from lifted to three times FZMAX, large camber:
    finite forces and moments (no NaN), in range or clamped."""
    t = tyres[name].with_ranges(mode)
    fz_max = min(t.coefficients.FZMAX, 5 * t.coefficients.FNOMIN)
    kappa = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])[:, None, None, None]
    alpha = np.array([-1.5, -0.5, 0.0, 0.5, 1.5])[None, :, None, None]
    fz = np.array([-100.0, 0.0, 1.0, 0.5 * fz_max, 3 * fz_max])[None, None, :, None]
    gamma = np.array([-0.5, 0.0, 0.5])[None, None, None, :]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RangeWarning)
        s = t.steady_state(kappa, alpha, fz, gamma, speed_m_s=25.0)
    for field in ("longitudinal_force_n", "lateral_force_n", "aligning_torque_nm",
                  "overturning_moment_nm", "rolling_resistance_moment_nm",
                  "effective_rolling_radius_m", "loaded_radius_m"):
        value = np.broadcast_to(getattr(s, field), (5, 5, 5, 3))
        assert np.all(np.isfinite(value)), (field, np.argwhere(~np.isfinite(value))[:3])
    # a lifted wheel carries nothing
    np.testing.assert_array_equal(np.broadcast_to(s.lateral_force_n, (5, 5, 5, 3))[:, :, :2], 0.0)


def test_steady_state_outputs_are_one_definition_for_casadi(tyres):
    """Mx, My, R_e, R_l (the 6.2 iteration too) and the contact patch evaluate symbolically."""
    t = tyres["MagicFormula62_Parameters"]
    x = ca.SX.sym("x", 4)
    point = [-0.05, 0.08, 5500.0, -0.03]
    numeric = t.steady_state(*point, speed_m_s=22.0)
    symbolic = t.steady_state(x[0], x[1], x[2], x[3], speed_m_s=22.0)
    fields = ("overturning_moment_nm", "rolling_resistance_moment_nm", "aligning_torque_nm",
              "effective_rolling_radius_m", "loaded_radius_m", "contact_half_length_m",
              "angular_speed_rad_s")
    f = ca.Function("s", [x], [ca.vertcat(*(getattr(symbolic, k) for k in fields))])
    np.testing.assert_allclose(np.array(f(point)).ravel(), [getattr(numeric, k) for k in fields],
                               rtol=1e-12)


def test_pressure_outside_its_range_is_clamped_and_reported(tyres):
    t = tyres["MagicFormula61_Parameters"]            # PRESMIN/PRESMAX = 200 / 400 kPa
    with pytest.warns(RangeWarning, match=r"inflation pressure = 500000"):
        high = t.with_pressure(5e5)
    at_max = t.with_pressure(4e5)
    assert high.forces(-0.05, 0.1, 6000.0, 0.02) == at_max.forces(-0.05, 0.1, 6000.0, 0.02)
    with pytest.raises(tyre.TyreError, match="inflation pressure"):
        t.with_ranges("raise").with_pressure(5e5)
