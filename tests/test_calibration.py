"""The detector's confidence is calibrated against timing error, and quiet bounces timed well are
used for e."""

from __future__ import annotations

import numpy as np
import pytest

from lifter_lib import sound as A
from lifter_lib.sound import calibration as C
from lifter_lib.sound import detection


@pytest.fixture(scope="module")
def cal():
    return C.calibrate()


def test_the_default_threshold_is_the_calibrated_one(cal):
    """The default comes from the calibration (within one step of its grid: they cannot drift
    apart), and at it at least 95 % of the detections, false ones counted as misses, are timed well."""
    assert A.DetectorSettings().min_confidence == detection.MIN_CONFIDENCE
    assert abs(cal.threshold - detection.MIN_CONFIDENCE) <= C.GRID[1] - C.GRID[0] + 1e-12
    for thr in (cal.threshold, detection.MIN_CONFIDENCE):
        kept = cal.confidence >= thr
        assert np.mean(cal.error_s[kept] <= cal.tolerance_s) >= C.SHARE
    # every codec, rate and depth is in it, and it spans loud to barely audible impacts
    assert {"aac", "mp3", "opus", "vorbis", "mp2", "ac3", "PCM_U8", "PCM_32"} <= {c[2] for c in C.CASES}
    assert np.nanmax(cal.snr_db) >= 40 and np.nanmin(cal.snr_db) <= 3


def test_choose_threshold_is_the_lowest_that_keeps_95_percent_within_half_a_ms():
    conf = np.array([0.1, 0.2, 0.3, 0.4, 0.5] * 20)
    err = np.where(conf < 0.3, 2e-3, 1e-4)
    assert C.choose_threshold(conf, err) == 0.25  # keeps 0.3 and up
    assert C.choose_threshold(conf, np.full(conf.size, 1e-4)) == 0.0
    assert C.choose_threshold(conf, np.full(conf.size, 1e-2)) == 1.0
    # a detection that is no impact (error inf) counts against its confidence: 10 false ones at 0.1
    assert C.choose_threshold(np.r_[conf, [0.1] * 10], np.r_[np.full(conf.size, 1e-4), [np.inf] * 10]) == 0.15


def test_a_detection_that_is_no_impact_is_scored_as_a_miss():
    imp = A.detect_impacts(A.load_recording(C.fading_bounce(48_000, n=6)[0], 48_000))
    err, conf, extra = C._errors(imp, imp.times[1:] + 0.1, np.full(len(imp) - 1, 30.0), False)
    assert np.isinf(err).all() and np.isnan(conf).all() and extra.size == len(imp)


def _fading(case, seed=11, snr_db=(40.0, 3.0)):
    label, sr, how, clip, hum = case
    x, times, snr = C.fading_bounce(sr, snr_db=snr_db, seed=seed, clip=clip, hum=hum)
    raw, suffix = C.encode(x, sr, how)
    a = A.analyze(raw, name=f"fading.{suffix}")
    err, _, _ = C._errors(a.impacts, times, snr, how in C.ENCODERS)
    found = np.isfinite(err)
    delay = np.median(err[found & (snr >= 20)]) if how in C.ENCODERS else 0.0
    return a, err - delay, found, snr


@pytest.mark.parametrize("case", C.CASES, ids=[c[0] for c in C.CASES])
def test_quiet_bounces_are_used_for_e(case):
    """Phone codecs, clipped and 8-bit files whose bounces fade from 40 dB to 3 dB: every impact
    of 23 dB or more is kept (the old threshold dropped those below about 30 dB), and e (0.8 by
    construction) comes out within 0.01 from at least 6 impacts."""
    a, err, found, snr = _fading(case)
    assert found[snr >= 23].all(), (case[0], snr[~found])
    assert a.ok, a.message
    assert a.restitution.estimate == pytest.approx(0.8, abs=0.01)
    assert a.restitution.n_used >= 6


#: 8-bit files: their rounding (1/256 of full scale, 0.0023 rms) is louder than the added noise,
#: so an impact "10 dB over the noise" is 6 dB over what the file holds; and lossy codecs at a
#: voice rate (8-16 kHz), which keep too little of the plate's ring (to 4-8 kHz) to find a bounce
#: at 5 dB
_EIGHT_BIT = {"8-bit 8 kHz", "8-bit 22.05 kHz, clipped", "aac 16 kHz (m4a)", "opus 16 kHz (ogg)", "mp3 8 kHz"}


@pytest.mark.parametrize("seed", [21, 22, 23])
@pytest.mark.parametrize("case", [c for c in C.CASES if c[0] not in _EIGHT_BIT], ids=lambda c: c[0])
def test_faint_last_bounces_down_to_5_db(case, seed):
    """The last bounces swept from 20 dB down to 5 dB: every impact of 9 dB or more is found (most
    down to 5-6 dB, where the bounce after the last loud ones is looked for where it is due), every
    one reported is placed within 1 ms (after the codec's delay), none is reported that is not
    one, and e is right."""
    a, err, found, snr = _fading(case, seed=seed, snr_db=(20.0, 5.0))
    assert len(a.impacts) == found.sum(), (case[0], a.impacts.times)
    assert found[snr >= 9].all(), (case[0], snr[~found])
    assert np.all(np.abs(err[found]) <= 1e-3), (case[0], np.round(err * 1000, 2))
    assert a.restitution.estimate == pytest.approx(0.8, abs=0.002)


def test_due_bounces_are_found_down_to_5_db():
    """Over the formats and seeds of the sweep above, the impacts of 5 to 8 dB: at least 95 % are
    found (none was when the search did not know when a bounce is due; 80 % when the onset picker
    had to agree with every match), and all of 6 dB and up."""
    hits = [_fading(c, seed=s, snr_db=(20.0, 5.0))[2:] for c in C.CASES if c[0] not in _EIGHT_BIT for s in (21, 22)]
    found, snr = (np.concatenate(h) for h in zip(*hits, strict=True))
    assert found[snr < 9].mean() >= 0.95 and found[snr >= 6].all(), (found[snr < 9].mean(), found[snr >= 6].mean())


@pytest.mark.parametrize("case", C.CASES, ids=[c[0] for c in C.CASES])
def test_every_kept_impact_is_placed_within_a_ms(case):
    """... after the codec's constant delay (the median error of the loud impacts): within 1 ms
    from 10 dB up, within 1.5 ms below (8-bit files included); every impact reported is one of
    these, up to the file's end."""
    a, err, found, snr = _fading(case)
    assert np.all(np.abs(err[found & (snr >= 10)]) <= 1e-3), (case[0], np.round(err * 1000, 2))
    assert np.all(np.abs(err[found]) <= 1.5e-3), (case[0], np.round(err * 1000, 2))
    assert len(a.impacts) == found.sum(), (case[0], a.impacts.times)


def test_fewer_than_five_timed_says_how_many_were_heard_and_what_to_do():
    x, times, snr = C.fading_bounce(48_000, snr_db=(10.0, 3.0), n=8, seed=2)  # from 12 dB: e, from 6 impacts
    a = A.analyze(x, 48_000)
    assert a.status == "few-impacts"
    assert "heard" in a.message and "timed well enough" in a.message and "record closer" in a.message


#: the worst floor over 13 seeds (the lowest SNR [dB] of the 20 -> 5 dB sweep from which every impact
#: is placed within 1 ms; bench/detection.py --floor): 5 dB where every seed reaches it; the others as
#: measured, with the seeds that give no e (8-bit 8 kHz: none does, see bench/detection.py --floor)
FLOOR_DB = {"16-bit 48 kHz": 5.0, "24-bit 96 kHz, hum": 5.0, "32-bit 44.1 kHz, clipped": 5.0, "opus (ogg)": 5.0,
            "vorbis (ogg)": 5.0, "aac (m4a)": 5.0, "mp3": 5.0, "ac3": 5.0, "mp2": 5.0, "opus 16 kHz (ogg)": 7.7,
            "aac 16 kHz (m4a)": 17.3, "8-bit 22.05 kHz, clipped": 20.0, "mp3 8 kHz": 20.0}
NO_E = {"mp3 8 kHz": 1}


@pytest.mark.parametrize("case", [c for c in C.CASES if c[0] in FLOOR_DB], ids=lambda c: c[0])
def test_the_floor_over_13_seeds(case):
    """Every impact from the case's floor up is placed within 1 ms (after the codec's delay) on each
    of 13 seeds, and e is within 0.01 of 0.8 on all but the few seeds that give none (too few impacts)."""
    floors, no_e = [], 0
    for seed in range(21, 34):
        a, err, found, snr = _fading(case, seed=seed, snr_db=(20.0, 5.0))
        good = found & (np.abs(err) <= 1e-3)
        miss = np.flatnonzero(~good)
        floors.append(snr[-1] if miss.size == 0 else snr[miss[0] - 1] if miss[0] else np.inf)
        if a.ok:
            assert a.restitution.estimate == pytest.approx(0.8, abs=0.01), (seed, a.restitution.estimate)
        no_e += not a.ok
    assert max(floors) <= FLOOR_DB[case[0]] + 0.05, (case[0], np.round(floors, 1))
    assert no_e <= NO_E.get(case[0], 0), (case[0], no_e)


def test_a_due_bounce_is_looked_for_where_the_line_through_its_run_puts_it():
    """From five impacts on, the line log T(k) through the run says when the next bounce is due: exactly
    for intervals that shrink by e, to the narrowest window; where the intervals scatter (a timing error
    of 1 ms), within a wider window that still holds the truth, and never wider than the search's."""
    t = 0.3 + np.concatenate([[0.0], np.cumsum(0.42 * 0.8 ** np.arange(7))])
    due, w = detection._next_due(t[:-1], 0.01)
    assert due == pytest.approx(t[-1], abs=1e-9) and w == detection.DUE_MIN_S
    jitter = np.random.default_rng(1).normal(0.0, 1e-3, t.size - 1)
    due, w = detection._next_due(t[:-1] + jitter, 0.01)
    assert detection.DUE_MIN_S < w <= 0.01 and abs(due - t[-1]) <= w
    assert detection._next_due(t[:-1] + 20 * jitter, 0.01)[1] == 0.01
