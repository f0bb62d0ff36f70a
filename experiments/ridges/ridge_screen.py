"""Quick screens for ridge work (the ridge study): a part of the sweep's grounds, and grounds of neither.

    python benchmarks/ridge_screen.py                 # screen: 45 ridges + 75 downslopes, ~2 min
    python benchmarks/ridge_screen.py --validation    # 49 ridges, 44 down-, 66 upslopes, ~2 min

``screen`` is the sweep's 45 up-then-down ridges and its -3, -6, -9, -12 and -15° downslopes at
every third start (0.17, 0.20, ... 0.59 m): what a controller change was tried on.
``validation`` is grounds the sweep does not walk (ridges starting at 0.22/0.27/0.33 m with
the down slope 0.33/0.41/0.52 m later, four more angle pairs, -4/-7/-10/-13° from 0.18 m
every 4 cm, and +21/+23.5/+24° from 0.175 m every 2 cm): the check that a choice made on the
sweep's grounds holds elsewhere. A ground passes as in
the sweep (``slope_range.py``): it walks its course and every on-slope estimate is within 1°.
"""

from __future__ import annotations

import argparse
import collections
import time

from slope_range import RIDGE_COURSE_STEPS, RIDGE_PAIRS_DEG, _walk_job, passes, sweep_jobs

from biped_slope_env.workers import process_pool

UPDOWN = [(a1, a2) for a1, a2 in RIDGE_PAIRS_DEG if a1 > 0 > a2]


def screen_jobs() -> list[tuple[tuple, int]]:
    ridges = [(segs, n) for segs, n, kind in sweep_jobs() if kind == "ridge"]
    downs = [(((round(0.17 + 0.03 * i, 2), a),), 10) for a in (-3.0, -6.0, -9.0, -12.0, -15.0)
             for i in range(15)]
    return ridges + downs


def validation_jobs() -> list[tuple[tuple, int]]:
    ridges = [(((x, a1), (round(x + gap, 2), a2)), RIDGE_COURSE_STEPS) for a1, a2 in UPDOWN
              for x in (0.22, 0.27, 0.33) for gap in (0.33, 0.41, 0.52)]
    ridges += [(((x1, a1), (x2, a2)), RIDGE_COURSE_STEPS) for x1, a1, x2, a2 in (
        (0.5, 5.0, 0.9, -5.0), (0.4, 9.0, 0.8, -7.0), (0.3, 7.0, 0.7, -11.0),
        (0.45, 11.0, 0.85, -9.0))]
    downs = [(((round(0.18 + 0.04 * i, 2), a),), 10) for a in (-4.0, -7.0, -10.0, -13.0)
             for i in range(11)]
    ups = [(((round(0.175 + 0.02 * i, 3), a),), 10) for a in (21.0, 23.5, 24.0)
           for i in range(22)]
    return ridges + downs + ups


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--validation", action="store_true", help="the grounds of neither set")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    jobs = validation_jobs() if args.validation else screen_jobs()
    t0 = time.time()
    with process_pool(args.workers) as ex:
        rows = list(ex.map(_walk_job, jobs))
    groups = collections.defaultdict(list)
    for (segs, _), r in zip(jobs, rows, strict=True):
        key = "ridges" if len(segs) > 1 else f"{segs[0][1]:g} deg"
        groups[key].append(passes(r))
    for key, ok in groups.items():
        print(f"{key}: {sum(ok)}/{len(ok)}")
    print(f"{len(jobs)} grounds in {time.time() - t0:.0f} s with {args.workers} workers")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
