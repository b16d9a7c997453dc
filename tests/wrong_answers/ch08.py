"""Wrong answers to Chapter 8's exercises (see tests/test_wrong_answers.py)."""
CHAPTER = "08-robustness.ipynb"
CASES = {
    "settle measure counted from the wrong end": ("def settle_bounces", """
        apex = np.asarray(apex, dtype=float)[::-1]
        outside = np.nonzero(np.abs(apex - Hr) > tol)[0]
        return 0 if outside.size == 0 else int(outside[0] + 1)"""),
    "settle measure that never says nan": ("def settle_bounces", """
        outside = np.nonzero(np.abs(np.asarray(apex, dtype=float) - Hr) > tol)[0]
        return int(outside[-1] + 1) if outside.size else 0"""),
    "the e error with the wrong sign in the map": ("def settle_map", """
        E, S = np.meshgrid(e_err, scale)
        p = base.c1
        runs = vary(base, e_real=p.e - E.ravel(), Kp=p.Kp * S.ravel(), Ki=p.Ki * S.ravel(),
                    Kpy=p.Kpy * S.ravel(), Kiy=p.Kiy * S.ravel())
        B = simulate_batch(runs)
        out = np.full(E.size, np.nan)
        for i in range(E.size):
            if not B.lost[i]:
                c = B.collisions(i)
                after = (c.time > 8.0) & np.isclose(c.Hr, 0.4)
                out[i] = settle_bounces(c.apex[after], 0.4, tol)
        return out.reshape(E.shape)"""),
}
