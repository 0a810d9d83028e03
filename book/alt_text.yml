# Alt text of every figure the notebooks show, keyed by notebook and cell id: tools/alt_text.py
# writes it into the published site (myst-nb's image alt, so the handouts printed from it too)
# and tools/publish.py into the slide decks (the <img> alt); the notebooks stay untouched. tests/test_publish.py fails when a cell
# with a figure has no entry here, or an entry names a cell that no longer draws one.
# Written from what each figure shows, without colours or line styles (those are the course
# style's, and change with it): what is plotted against what, and what the reader should see.
# One text per cell (myst-nb gives it to every image of that cell): describe all it draws.

00_the_paper:
  7e658145: >-
    Sketch titled "single-link flexible arm, seen from above (horizontal plane)": a round hub at
    the left, labelled hub I_h and angle y'(0, t), with a curved arrow for the torque u + d acting
    on it. From the hub a bent beam rises to the upper right, labelled with EI, rho A, length l
    and its modes phi_i(x), omega_i, zeta_i; a dashed straight line from the hub marks the rigid
    rotation q_0, and a dotted horizontal line the target direction. A small square near the root
    of the beam is the strain sensor, and a dot at the free end is the tip, at
    l q_0 + sum_i phi_i(l) q_i.

01_beam_modes:
  24d4efd1: >-
    Line plot of the scaled characteristic function against lambda = beta l from 0 to about 13,
    for the printed hub inertia ratio r = 0.000779. The curve starts at zero, swings between
    about -1.4 and 1.2 and crosses zero four times; the four crossings, near 3.90, 6.92, 9.70
    and 12.18, are marked as the roots.
  85aa9fb1: >-
    Line plot titled "Flexible modes of the printed Table 1 arm": the first three mode shapes
    phi_i(x) along the arm, x from 0 (hub) to 0.5 m, at 8.03, 25.24 and 49.63 Hz. All start at
    zero at the hub; mode 1 has one node along the arm, mode 2 two and mode 3 three; the tip
    values are about -0.57, 0.56 and -0.53.
  45b8855d: >-
    Log-log plot of the first three natural frequencies omega_1 to omega_3 in rad/s against the
    hub inertia I_h from 1e-5 to 1e2 kg m^2. Each frequency falls in an S-shaped step from its
    pinned-free limit (dashed horizontal line) at small hub inertia to its clamped-free limit
    (dotted line) at large hub inertia. Vertical lines mark the printed I_h (about 7e-5), where
    omega_1 is still near its pinned limit of about 50 rad/s, and the calibrated I_h (6.2e-3),
    where the omega_1 curve crosses a solid horizontal line at the identified 26.06 rad/s.
  3e407049: >-
    Still of the hub-inertia explorer before it runs: the first three normalised mode shapes
    along the arm, x from 0 to 0.5 m, at 8.03, 25.24 and 49.63 Hz, for I_h = 6.92e-05 kg m^2 and
    omega_1 = 50.46 rad/s (the printed Table 1). Running the notebook turns it into a slider
    that moves the hub inertia and redraws the shapes.

02_reduced_model:
  4df59e4a: >-
    Bode plot, torque to tip position, 1 to 1000 rad/s, of the control model (3) and the 3-mode
    model. Magnitude: both fall along the rigid-body slope and share the resonance peak at
    26 rad/s; the 3-mode model adds two more peaks, near 78 and 206 rad/s, where the control
    model keeps falling smoothly. Phase: both start at -180 degrees and drop to -360 at 26 rad/s;
    the 3-mode model drops further to -540 and -720 degrees at its two higher modes.
  2f1b770c: >-
    Bode plot, torque to hub angle (the collocated output), 1 to 1000 rad/s, of the 3-mode
    model. The magnitude shows an antiresonance dip just below each resonance peak: dips near
    11.6, 73 and 204 rad/s, peaks near 26, 78 and 206 rad/s. The phase stays at -180 degrees
    except between each dip and its peak, where it rises towards 0, so it never falls below -180.
  eb8aa7ac: >-
    Log-log plot titled "flexible part of torque to tip: what truncation leaves out": magnitude
    of the flexible tip response against omega from 1 to 1000 rad/s for the control model (3),
    the 3-mode and the 6-mode model. All three agree up to the first resonance at 26 rad/s. Above
    it the control model falls smoothly, while the 3-mode and 6-mode models show further
    resonances near 78 and 206 rad/s and a deep antiresonance near 150 rad/s; only the 6-mode
    model has the peaks near 400, 650 and 1000 rad/s.

03_sliding_mode_control:
  1cfb1c91: >-
    Two stacked panels over the first 0.08 s of the Fig. 3 run, comparing the signum switching
    law with a saturation of width 0.05. Top, torque u: with the signum the torque switches
    between about +0.45 and -0.45 N m every few milliseconds for the whole window; with the
    saturation it settles within 5 ms near zero. Bottom, sliding variable s: both fall from
    0.09 to zero within 5 ms; with the signum s then zigzags between about -0.01 and 0.02, with
    the saturation it stays at zero.
  b12f39e5: >-
    Two stacked panels titled "Fig. 3: SMC, no disturbance", over 5 s. Top, tip in mm: the tip
    starts at 50 mm and decays towards zero while oscillating, still swinging by about 3 mm at
    5 s; the elastic part of the deflection oscillates by about 2 mm throughout and does not die
    out. Bottom, torque u: a spike to -0.45 N m at the start, then a steady oscillation of about
    0.04 N m amplitude.
  4e603ab3: >-
    Three stacked panels titled "Fig. 4: SMC, 0.2 sin(2 pi 4.15 t) N m", over 5 s. Top, tip in
    mm: almost the same decaying oscillation from 50 mm as without disturbance, with the elastic
    part swinging by about 2 mm. Middle, torque u: a sine of about 0.2 N m amplitude, cancelling
    the disturbance. Bottom: the disturbance d, a 0.2 N m sine at 4.15 Hz; the estimate d_est
    stays at zero, since SMC has no estimator.
  5b18ff24: >-
    Semi-log plot of the vibration RMS in mm against the switching gain k from 0.1 to 0.6 N m,
    one line with points for the signum and for boundary widths 0.05, 0.2 and 1.0, with a dotted
    vertical line at k = |d| = 0.2 N m. Below k = |d| every variant vibrates by about 4 to 10 mm.
    Above it the signum drops to about 0.3 mm and width 0.05 falls below 1 mm, while the wider
    layers fall slowly: width 0.2 to about 1.2 mm and width 1.0 only to about 5 mm at k = 0.6.

04_disturbance_estimator:
  3a59a8f7: >-
    Four stacked panels titled "Fig. 5: SMCDE, 0.5 sin(2 pi 4.15 t) N m", over 5 s. Tip: the same
    decaying oscillation from 50 mm as in Fig. 3, with an elastic part of about 2 mm. Torque u:
    a sine of about 0.5 N m amplitude. Disturbance: the estimate d_est lies on top of the true
    0.5 N m sine, indistinguishable at this scale. Estimation error d - d_est: after a spike of
    0.018 N m at the start, a fast oscillation within about plus or minus 0.006 N m.
  7dee7460: >-
    Two stacked panels titled "30 ms of Fig. 5: the average lags, the extrapolation leads, the
    hold saws", from 1.000 to 1.030 s. Top: the true disturbance rising from 0.40 to its crest of
    0.50 N m and turning down; the held estimate d_est is a staircase hugging it, one step per
    millisecond, and the averages d_average(T), marked with crosses, lie slightly below the
    curve while it rises. Bottom: the error d - d_est is a sawtooth of about plus or minus
    0.003 N m that shrinks near the crest, where the disturbance is flat, and grows again after it.
  36faacf8: >-
    Four stacked panels titled "Fig. 6: SMCDE, 0.5 sin(2 pi 10 t) N m", over 5 s. Tip: the same
    decaying oscillation from 50 mm with an elastic part of about 2 mm. Torque u: a sine of about
    0.5 N m at 10 Hz. Disturbance: the estimate lies on top of the true 10 Hz sine. Estimation
    error: after a spike of about 0.045 N m at the start, an oscillation within about plus or
    minus 0.015 N m, more than twice that of Fig. 5 at 4.15 Hz.

05_delta_and_frequency:
  b380df73: >-
    Still of the delta and frequency explorer before it runs, four stacked panels over 2 s for
    SMCDE with k = 0.45 N m, sat(s/0.05), delta = 1 ms, Taylor order 1 and d = 0.5 sin(2 pi 4.15 t)
    N m, the arm starting at rest. Tip: a few micrometres, within plus or minus 5. Torque u: a
    0.5 N m sine cancelling the disturbance. Disturbance: the estimate on top of the true sine.
    Estimation error: within about plus or minus 7 mN m, its envelope pulsing twice per period
    of the disturbance. Running the notebook adds sliders and buttons that redraw it.
  9ae0dae4: >-
    Still of the live map before it runs: two maps side by side over the sampling period delta
    (horizontal, 0.1 to 20 ms) and the disturbance frequency f (vertical, 0.5 to 40 Hz), log
    scales, for SMCDE with k = 0.45 N m, a layer of 0.05, Taylor order 1 and a 0.5 N m sine; no
    case diverged. Left, the estimation error over A: dark, near 1e-4, at small delta and low f,
    rising along lines of constant f delta to about 1 in the top right corner. Right, the
    vibration RMS: dark, about a micrometre, left of the dotted line at 2 Phi / (g k), about 3 ms,
    and millimetres right of it, brightest near 10 Hz. The paper's two points (stars at 1 ms,
    4.15 and 10 Hz) sit in the dark part of both. Running the notebook adds the sliders.
  820622c7: >-
    Log-log plot of the RMS estimation error divided by the amplitude A against omega delta in
    radians, from 1e-3 to about 5. Solid curves: the error law for Taylor orders 0, 1 and 2, and
    a dotted line for the zero-order hold alone, omega delta / sqrt(24). Points: simulations for
    each order with a 1-mode and a 3-mode plant. The points lie on their order's law curve. Order
    0 runs about 3.5 times above the hold line; orders 1 and 2 sit on the hold line up to about
    omega delta = 0.2 and rise above it towards 1, order 2 fastest.
  67c104b7: >-
    Four colour maps, titled "estimation error (for SMC, the disturbance itself)", of
    RMS(d - d_est) / A over delta from 0.1 to 20 ms (horizontal, log) and disturbance frequency
    from 0.5 to 40 Hz (vertical, log), for SMC and SMCDE of orders 0, 1 and 2, on one log colour
    scale from 1e-4 to 2. Stars mark the paper's Fig. 5 and Fig. 6 points at delta = 1 ms; a
    dotted vertical line marks the boundary-layer loop limit near 3 ms and a dashed line in the
    top right corner the Nyquist limit. SMC is uniform at about 0.7 (no estimate). For SMCDE the
    error grows towards large delta and high frequency, from about 1e-4 at the bottom left to
    above 1 at the top right; orders 1 and 2 are lower than order 0 at small delta and low
    frequency.
  2dad8870: >-
    Four colour maps, titled "residual tip vibration, 1-2 s, arm starting at rest", of the
    vibration RMS in mm over delta from 0.1 to 20 ms and disturbance frequency from 0.5 to 40 Hz
    (both log), for SMC and SMCDE of orders 0, 1 and 2, on one log colour scale from 1e-3 to
    50 mm, with the paper's Fig. 5 and Fig. 6 points starred, the boundary-layer loop limit near
    3 ms dotted and the Nyquist limit dashed. SMC vibrates by 0.1 to 10 mm everywhere, in
    horizontal bands that depend on frequency. SMCDE is far quieter left of the 3 ms line:
    order 0 mostly between 1e-3 and 0.1 mm, orders 1 and 2 below 1e-3 mm except for a band near
    12 Hz (the second arm mode); right of the line all three vibrate by 0.1 to 10 mm.
  d2025705: >-
    Log-log plot of the RMS estimation error in N m against delta from 0.1 to 20 ms for Taylor
    order 1, at 4.15 Hz and at 10 Hz: simulated points and the error law as lines, with a dotted
    vertical line at the loop limit near 3 ms. The points lie on their law curves across the
    whole range, on both sides of the limit; the 10 Hz error is 2.4 to 4.3 times the 4.15 Hz one,
    and both grow with delta, from about 3e-4 and 6e-4 N m at 0.1 ms to 0.1 and 0.5 N m at 20 ms.

06_beyond_the_paper:
  3f1f6204: >-
    Line plot titled "SMCDE, 0.5 sin(2 pi 4.15 t) N m, same k, delta, boundary": the tip in mm
    over 5 s for the paper's sliding surface and for the designed one, both starting at 50 mm.
    With the paper's surface the tip decays while oscillating, still swinging by about 3 mm at
    5 s; with the designed surface it decays smoothly, without oscillation, and stays within
    1 mm after about 2.1 s.
  e07ae9ed: >-
    Two log-log panels against the strain noise standard deviation from 1e-9 to 1e-7, for SMCDE
    of Taylor order 0, SMCDE of order 1 and SMCPE. Left, estimation error RMS in N m; right,
    chattering in N m/s. Both grow with the noise. SMCDE order 0 and SMCPE lie on top of each
    other in both panels (0.02 to 0.065 N m; 57 to 150 N m/s); order 1 is about two to three
    times higher (0.055 to 0.16 N m; 140 to 330 N m/s).

06b_steps_and_torque_limits:
  dc462870: >-
    Staircase plot of the disturbance estimate in N m from 0.995 to 1.012 s, for a 0.3 N m step
    disturbance at 1.0005 s (dotted), for Taylor orders 0, 1 and 2 and for order 2 with a jump
    guard of 0.05 N m. Order 0 climbs to 0.3 N m in two steps, at 1.001 and 1.002 s, without
    overshoot; order 1 overshoots to 0.45 N m for one period; order 2 overshoots to 0.45 N m for
    two periods and then dips to 0.15 N m before settling; with the jump guard order 2 follows
    exactly the order-0 staircase.
  5fa42f0c: >-
    Three maps of the estimate's overshoot divided by the step size for a 0.3 N m step, over
    delta of 0.5, 1, 2 and 4 ms (horizontal) and Taylor order 0 to 3 (vertical), with the value
    written in each cell, on a linear scale from 0 to 3. Left, step at 1 s (on a sample instant),
    no guard: order n overshoots by n steps at every delta (0, 1, 2 and 3). Middle, step at
    1.0003 s (between samples), no guard: none for order 0, and for orders 1 to 3 a fraction
    of the step that changes with delta, from 0.4 (order 1 at 1 ms) to 2.7 (order 3 at 4 ms).
    Right, step at 1.0003 s with a 0.05 N m guard: no overshoot at 0.5 and 1 ms, and what the
    guard misses at 2 and 4 ms, at most 0.15 (orders 1 and 3 at 2 ms).

07b_model_error_and_successors:
  d4ea26b7: >-
    Two tables drawn as colour maps (log colour scale), "SMCDE, paper surface" and "SMCDE,
    designed surface": vibration RMS in mm when the plant's omega_1, I_t or phi_1'(0) (rows) is
    scaled by 0.75, 0.9, 1.1 or 1.25 (columns), values written in the cells. Paper surface: 0.82
    to 1.55 mm for omega_1, 9.72 mm for I_t x0.75 and 1.11 mm for the other I_t factors, 0.85 to
    1.32 mm for phi_1'(0). Designed surface: 0.05 to 0.07 mm everywhere except I_t x0.75, where
    the run diverges ("div").
  1497e9d2: >-
    Log-log plot titled "0.5 N m sine, delta = 1 ms, knob 300 rad/s; markers: batch runs": the
    estimation error RMS at the samples in N m against omega delta from about 5e-4 to 0.25, for
    SMCDE, DOB, ESO and UDE; lines (solid, dashed, dash-dot, dotted) are each estimator's error
    law, open markers (circle, square, triangle, diamond) the simulated
    runs, which lie on their lines. SMCDE is lowest, five to ten times below the others (1e-4 to
    0.045 N m); UDE and DOB are close together in the middle, and ESO is highest (1e-3 to
    0.35 N m).
  3c71e062: >-
    Still of the estimator explorer before it runs, four stacked panels over 2 s for the ESO with
    k = 0.45 N m, sat(s/0.05), delta = 1 ms, omega_b = 300 rad/s and d = 0.5 sin(2 pi 4.15 t) N m.
    Tip: within plus or minus 0.4 mm. Torque u: a 0.5 N m sine. Disturbance: the estimate lags
    slightly behind the true sine. Estimation error: a sine of about 90 mN m amplitude at the
    disturbance's frequency. Running the notebook adds controls to change the estimator and
    its settings.
