"""The verdict scoreboard: every claim of the paper, the course's verdict, where it is shown.

One source for notebook 00 (``fl.scoreboard.markdown(links=True)``, displayed by a cell) and
the README (the table between its ``site: scoreboard`` markers, ``markdown()``);
``tests/test_scoreboard.py`` fails when the README's table is not this one.
"""
from __future__ import annotations

__all__ = ["NOTEBOOKS", "ROWS", "markdown"]

#: notebook number -> file name (``04b`` is the second part of notebook 04, and so on)
NOTEBOOKS = {"00": "00_the_paper", "01": "01_beam_modes", "02": "02_reduced_model",
             "03": "03_sliding_mode_control", "04": "04_disturbance_estimator",
             "04b": "04b_smcde_in_action", "05": "05_delta_and_frequency",
             "06": "06_beyond_the_paper", "06b": "06b_steps_and_torque_limits",
             "07": "07_successors_and_robustness", "07b": "07b_model_error_and_successors"}

INTRO = ("Every claim of the paper, tested in an ideal simulation of the calibrated arm (three-mode "
         "plant, one-mode controller) unless the row says otherwise; the numbers behind each "
         "verdict are computed in the notebook named.")

#: (claim, verdict, [(notebook, section), ...]); section "" names the notebook alone
ROWS = (
    ("Fig. 3: SMC settles the tip without residual vibration",
     "**not confirmed** with equal gradients: the sliding motion keeps a lightly damped pair "
     "(damping ratio 0.003) and the tip rings for the whole run",
     [("03", "section 3.4")]),
    ("Fig. 4: under a resonant disturbance SMC alone leaves large vibration",
     "**confirmed only when** k < \\|d\\| or the boundary layer is wide; with the printed "
     "k = 0.45 > 0.2 N m and a narrow layer SMC rejects it",
     [("03", "section 3.5")]),
    ("Figs 5-6: SMCDE settles the tip under 0.5 N m (more than k) at 4.15 and 10 Hz",
     "**confirmed**: the vibration equals the undisturbed run's (the ringing of the surface "
     "remains)",
     [("04", "section 4.6")]),
    ("the estimate follows the disturbance",
     "**confirmed**: the error is a small fraction of the amplitude",
     [("04b", "section 4.7")]),
    ("the estimation error grows with the frequency, because of the sampling time",
     "**confirmed and made precise**: it is a function of omega delta alone",
     [("04b", "4.7"), ("05", "5.2")]),
    ("one flexible mode is enough for the control model",
     "**confirmed only when** the controller puts little into the second mode's band; mode 2 "
     "is what remains once mode 1 is damped",
     [("02", "2.3"), ("06", "6.2")]),
    ("the estimator needs no state derivatives, unlike SMCPE, and so is less sensitive to noise",
     "**contradicted**: the difference of s is a difference of velocities, amplified by "
     "1/(g delta); under noise SMCDE of order 0 and SMCPE behave alike and order 1 is the "
     "noisiest",
     [("06", "section 6.4")]),
    ("(future work) step disturbances",
     "**open in the paper**: the extrapolation overshoots at a step; a jump guard fixes it",
     [("06b", "section 6.5")]),
    ("the scheme works on the rig's sensors (encoder, filtered root strain)",
     "**confirmed, with a state estimate the paper does not describe**: a Kalman filter that "
     "models the analog filter, a disturbance state and mode 2; with 4096 counts/rev and a "
     "12-bit strain channel SMCDE stays within 1.2-1.9x of the ideal and below SMC with the same "
     "sensors, up to 10x the nominal strain noise; on the paper's barely damped surface the "
     "margin is thin (at 4096 counts the loop is unstable from 11x to 56x; a finer encoder or a "
     "damped surface removes the band)",
     [("07", "section 7.2")]),
    ("(implicit) the variable-structure design is robust to model error",
     "**partly**: SMCDE absorbs +-25 % in omega_1 and phi_1'(0); an inertia 17 % below the "
     "model breaks order 1, and the printed Table 1 plant makes the calibrated SMCDE diverge",
     [("07b", "section 7.3")]),
    ("(since the paper) DOB, ESO, UDE",
     "SMCDE of order 0 **is** the deadbeat ESO and a DOB with Q = 1; with ideal states "
     "SMCDE's estimate is 10-20x better; with the rig's sensors the filtered estimators chatter "
     "5-7x less",
     [("07b", "section 7.4")]),
)


def _where(places, links: bool) -> str:
    parts = []
    for nb, section in places:
        name = f"[{nb}]({NOTEBOOKS[nb]}.ipynb)" if links else nb
        parts.append(f"{name}, {section}" if section.startswith("section") else
                     f"{name} {section}".strip())
    return ", ".join(parts)


def markdown(links: bool = False, intro: bool = True) -> str:
    """The scoreboard as a markdown table (with the intro sentence above it).

    Parameters
    ----------
    links : bool
        Link each notebook number to its file (for notebook 00, which sits beside them).
    intro : bool
        Start with the sentence that says what was tested.
    """
    lines = [INTRO, ""] if intro else []
    lines += ["| claim of the paper | verdict | where |", "|---|---|---|"]
    lines += [f"| {claim} | {verdict} | {_where(places, links)} |" for claim, verdict, places in ROWS]
    return "\n".join(lines) + "\n"
