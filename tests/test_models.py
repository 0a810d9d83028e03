"""State-space models (1)-(3): structure, poles, the errata, reduced against n-mode."""
import numpy as np
import pytest

import flexarm_lib as fl


def test_state_space_structure(calibrated):
    m = fl.arm_model(calibrated, 3)
    It = calibrated.total_inertia
    modes = fl.hub_beam_modes(calibrated, 3)
    assert m.A.shape == (8, 8) and m.B.shape == (8, 1) and m.C.shape == (2, 8)
    # rigid double integrator (erratum: the printed A is garbled)
    np.testing.assert_array_equal(m.A[:2, :2], [[0, 1], [0, 0]])
    assert m.B[1, 0] == pytest.approx(1 / It)
    for i in range(3):
        j = 2 + 2 * i
        assert m.A[j + 1, j] == pytest.approx(-modes.omega[i] ** 2)
        assert m.B[j + 1, 0] == pytest.approx(modes.slope_at_hub[i] / It)
        assert m.C[0, j] == pytest.approx(modes.tip_deflection[i])
        assert m.C[1, j] == pytest.approx(modes.slope_at_hub[i])     # erratum: phi_i'(0)
    assert m.C[0, 0] == calibrated.length and m.C[1, 0] == 1.0
    assert m.state_names[:4] == ["q0", "q0_dot", "q1", "q1_dot"]
    sys = m.ss
    assert sys.input_labels == ["torque"] and sys.output_labels == ["tip", "hub_angle"]


def test_poles_are_damped_modes(calibrated):
    m = fl.arm_model(calibrated, 3, zeta=[0.01, 0.02, 0.03])
    w, z = m.omega, m.zeta
    expected = np.concatenate([[0, 0], -z * w + 1j * w * np.sqrt(1 - z**2),
                               -z * w - 1j * w * np.sqrt(1 - z**2)])
    got = m.poles()
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), atol=1e-6)


def test_control_model_is_paper_eq3(calibrated, printed):
    cm = fl.control_model(printed)
    assert cm.omega[0] == 26.06 and cm.zeta[0] == 0.00518
    # for the calibrated set the reduced model equals the one-mode hub-beam model
    a, b = fl.control_model(calibrated), fl.arm_model(calibrated, 1)
    np.testing.assert_allclose(a.A, b.A, rtol=1e-9)
    np.testing.assert_allclose(a.B, b.B, rtol=1e-12)
    np.testing.assert_allclose(a.C, b.C, rtol=1e-12)


def test_tip_response_equals_shape_sum(calibrated):
    """Tip output is y(l) of the modal expansion: the modes' own shape at x = l."""
    m = fl.arm_model(calibrated, 4)
    np.testing.assert_allclose(m.C[0, 2::2], m.modes.shape([calibrated.length])[:, 0], rtol=1e-12)


def test_frequency_response_matches_modal_sum(calibrated):
    m = fl.arm_model(calibrated, 3)
    w = np.array([5.0, 26.0, 100.0])
    got = fl.flexible_frequency_response(m, w)
    s = 1j * w
    r = m.tip_residues()
    expected = sum(r[i] / (s**2 + 2 * m.zeta[i] * m.omega[i] * s + m.omega[i] ** 2) for i in range(3))
    np.testing.assert_allclose(got, expected, rtol=1e-10)


def test_participation_first_mode_dominates(calibrated):
    part = fl.participation(fl.arm_model(calibrated, 5))
    assert part["static_share"].sum() == pytest.approx(1.0)
    assert part["static_share"][0] > 0.9
    assert np.all(np.diff(np.abs(part["static"])) < 0)


def test_bad_zeta(calibrated):
    for bad in [-0.1, 1.0, [0.1, 0.2]]:
        with pytest.raises(fl.ParameterError, match="zeta"):
            fl.arm_model(calibrated, 3, zeta=bad)
