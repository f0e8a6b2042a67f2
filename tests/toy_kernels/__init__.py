"""Hand-written kernel modules that follow the kernel contract (docs/ARCHITECTURE.md), for tests.

- ``harmonic``: x'' = -omega^2 x, exact solution; event x = 0 (a smooth, non-switching event),
  outputs energy, phase angle (an ANGLE_OUTPUTS entry) and x^2.
- ``bouncer``: x'' = -x - H(x - g) (k (x - g) + c x'), a stiff spring-damper wall at x = g; the
  damping term makes the right-hand side jump at contact onset and exit. Piecewise linear, so
  exactly solvable between impacts.
- ``slip``: a block on a moving belt with regularised Coulomb friction (continuous right-hand
  side with a kink at |v_rel| = v_st), stick-slip.
- ``blowup``: y' = y^2, finite-time blow-up at t = 1/y0.
- ``chatter``: x' = -sign(x) (with x' = +1 at x = 0): reaches x = 0 at t = x0 and then chatters
  (a sliding mode), to exercise the Zeno guard.
"""
