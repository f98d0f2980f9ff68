#!/usr/bin/python3
"""Tests of the ensemble tools (tools/ensemble, tools/sweep --seeds, tools/bridgelb_runs.py).

  test_ensemble.py stats                      the Wilson interval against published values,
                                              quartiles, and what the statistics count
  test_ensemble.py resume BRIDGELB WORKDIR    a killed ensemble resumes: finished members are
                                              not rerun, the one killed midway continues from
                                              its checkpoint
  test_ensemble.py sweep BRIDGELB WORKDIR     a sweep of ensembles with a diverging value and a
                                              refused one: both counted, the reports written
Each prints what it checked and exits 1 on the first failure.
"""
import csv
import glob
import json
import os
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import bridgelb_runs as runs  # noqa: E402

CASE = os.path.join(HERE, "tiny_slot.toml")


def check(cond, what):
    if not cond:
        print("FAIL:", what, flush=True)
        sys.exit(1)
    print("ok:", what, flush=True)


def test_stats():
    # Newcombe (1998), Table I, method 3 (Wilson score interval without continuity correction),
    # and 7/10 (the quickstart count): published to 4 decimals.
    published = [(81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605), (0, 20, 0.0000, 0.1611),
                 (1, 29, 0.0061, 0.1718), (7, 10, 0.3968, 0.8922)]
    for k, n, lo, hi in published:
        p, l, h = runs.wilson(k, n)
        check(abs(l - lo) < 5e-5 and abs(h - hi) < 5e-5,
              f"Wilson {k}/{n}: {l:.4f}-{h:.4f} (published {lo:.4f}-{hi:.4f})")
    p, l, h = runs.wilson(10, 10)
    check(h == 1.0 and abs(l - 0.7225) < 5e-5, f"Wilson 10/10: {l:.4f}-{h:.4f} (upper bound 1)")
    check(runs.wilson(0, 0) == (None, None, None), "Wilson 0/0: no interval")
    # Quartiles by linear interpolation at (n-1)q: 1..5 → 2, 3, 4; 1..4 → 1.75, 2.5, 3.25.
    q = runs.median_iqr([5, 1, 4, 2, 3])
    check((q["q1"], q["median"], q["q3"]) == (2, 3, 4), "quartiles of 1..5")
    q = runs.median_iqr([4, 1, 3, 2, float("nan"), None])
    check((q["n"], q["q1"], q["median"], q["q3"]) == (4, 1.75, 2.5, 3.25),
          "quartiles of 1..4, NaN and null left out")

    # What the statistics count: 3 members with a verdict (2 plugged), 1 diverged, 1 failed.
    def member(kind, plugged=False, bridge_t=None, spurt=None, q=None):
        s = None
        if kind != "failed":
            s = {"status": "diverged" if kind == "diverged" else "completed",
                 "end": {"criterion": "simulation.end_time"},
                 "study": {"plugged": plugged, "first_bridge_time_s": bridge_t,
                           "first_bridge_distance_m": None if bridge_t is None else 1e-3,
                           "spurt_loss_ratio": spurt,
                           "q_ratio_at_passed_ratio": [{"passed_ratio": 1.0, "q_ratio": q}]}}
        return {"outcome": kind, "summary": s, "seed": 0, "wall_s": 2.0}

    st = runs.ensemble_stats([member("ok", True, 0.01, 0.5, 0.2), member("ok", True, 0.03, 1.5, 0.1),
                              member("ok", False, 0.02, None, None),
                              member("diverged", True, 0.01), member("failed")])
    check((st["members"], st["with_verdict"], st["diverged"], st["failed"]) == (5, 3, 1, 1),
          "5 members: 3 with a verdict, 1 diverged, 1 failed")
    check(st["plugged"] == 2 and abs(st["plug_probability"]["p"] - 2 / 3) < 1e-12,
          "plug probability 2/3 over the members with a verdict only")
    check(st["bridged"] == 3 and st["first_bridge_time_s"]["median"] == 0.02,
          "bridge probability 3/3, median first-bridge time 0.02 s")
    check(st["spurt_loss_ratio"]["median"] == 1.0, "spurt loss median over the plugged: 1.0")
    e = st["q_ratio_at_passed_ratio"][0]
    check(e["n"] == 2 and abs(e["median"] - 0.15) < 1e-12, "Q/Q0 at V/V_f 1: 2 reached, median 0.15")

    # A member's identity names a repository case by its path in the repository, so members kept
    # in the repository (docs/study/refsweep-members) match in any checkout; a record written with
    # the absolute path of another checkout matches the same case, not another case or overrides.
    case = os.path.join(runs.REPOSITORY, "cases", "quickstart.toml")
    ident = runs.Member(case, "unused", ["output.vtk=false"], seed=3).identity()
    check(ident["case"] == os.path.join("cases", "quickstart.toml"), f"identity of a repository case: {ident}")
    other = {"case": "/elsewhere/bridgelb/cases/quickstart.toml", "sets": ident["sets"]}
    check(runs.same_identity(other, ident), "a record from another checkout is the same member")
    check(not runs.same_identity(dict(other, case="/elsewhere/bridgelb/cases/other.toml"), ident),
          "a record of another case is not")
    check(not runs.same_identity(dict(other, sets=["output.vtk=true", "dem.seed=3"]), ident),
          "a record of other overrides is not")


def tool(name, *args):
    return [os.path.join(ROOT, "tools", name), *args]


def summary_of(folder):
    return runs.read_summary(folder)


def test_resume(bridgelb, work):
    out = os.path.join(work, "ens")
    cmd = tool("ensemble", CASE, "--seeds", "3", "--jobs", "1", "--threads", "1", "--out", out,
               "--bridgelb", bridgelb)
    # Run until seed 1 has ended and seed 2 has written a checkpoint, then kill the ensemble and
    # its member at once (SIGKILL: no summary, no last checkpoint).
    p = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and p.poll() is None:
        if runs.ended(summary_of(os.path.join(out, "seed=1"))[1]) and \
                runs.newest_checkpoint(os.path.join(out, "seed=2")):
            break
        time.sleep(0.02)
    check(p.poll() is None, "the ensemble was still running when seed 2 had checkpointed")
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    s1_path, _ = summary_of(os.path.join(out, "seed=1"))
    s1_mtime = os.path.getmtime(s1_path)
    check(not runs.ended(summary_of(os.path.join(out, "seed=2"))[1]),
          "seed 2 killed midway: no ended summary")
    check(not os.path.exists(os.path.join(out, "seed=3")), "seed 3 not started")
    # collected now, the killed and the unstarted member are unfinished, not failed
    r = subprocess.run(cmd + ["--collect-only"], capture_output=True, text=True)
    with open(os.path.join(out, "ensemble.json")) as f:
        c = json.load(f)["cases"][0]
    check((c["with_verdict"], c["failed"], c["unfinished"], c["unfinished_seeds"]) == (1, 0, 2, [2, 3]),
          f"collect-only mid-ensemble: 1 with a verdict, seeds 2 and 3 unfinished (got {c})")
    check(r.returncode == 0, f"collect-only with unfinished members exits 0 (got {r.returncode})")

    r = subprocess.run(cmd, capture_output=True, text=True)
    print(r.stdout)
    check(r.returncode == 0, f"the resumed ensemble exits 0 (got {r.returncode}: {r.stderr[-400:]})")
    check("seed=1: finished before, not rerun" in r.stdout, "seed 1 skipped on resume")
    check(os.path.getmtime(s1_path) == s1_mtime, "seed 1's summary untouched")
    with open(os.path.join(out, "seed=2", "member.json")) as f:
        rec2 = json.load(f)
    check(rec2["resumed_from"] and "--restart" in rec2["command"],
          f"seed 2 resumed from its checkpoint {rec2['resumed_from']}")
    with open(os.path.join(out, "ensemble.json")) as f:
        ens = json.load(f)
    c = ens["cases"][0]
    check(ens["members_run_now"] == 2, "2 members run on resume (seeds 2 and 3)")
    check((c["members"], c["with_verdict"], c["failed"], c["diverged"]) == (3, 3, 0, 0),
          "3 members, all with a verdict")
    # Seed 2 resumed from a checkpoint ends at the same time as a straight run would.
    s2 = summary_of(os.path.join(out, "seed=2"))[1]
    check(abs(s2["time_s"] - 0.2) < 1e-9, f"seed 2 ran to its end time ({s2['time_s']} s)")
    for f in ("ensemble.csv", "members.csv", "ensemble.png"):
        check(os.path.getsize(os.path.join(out, f)) > 0, f"{f} written")
    print(f"member wall time median {c['member_wall_s']['median']:.2f} s")


def test_sweep(bridgelb, work):
    out = os.path.join(work, "sweep")
    # 20 Pa: the case; 2000 Pa: a flow far past the lattice's speed limit, which diverges;
    # "abc": not a number, refused before the run (exit 2).
    r = subprocess.run(tool("sweep", CASE, "boundary.y_min.pressure", "20", "2000", "abc",
                            "--seeds", "2", "--jobs", "2", "--threads", "1", "--out", out,
                            "--bridgelb", bridgelb, "--set", "simulation.end_time=0.005",
                            "--set", "checkpoint.every_steps=0"),
                       capture_output=True, text=True)
    print(r.stdout)
    check(r.returncode == 1, f"a sweep with failed members exits 1 (got {r.returncode})")
    with open(os.path.join(out, "ensemble.csv")) as f:
        rows = {row["value"]: row for row in csv.DictReader(f)}
    check(set(rows) == {"20", "2000", "abc"}, "one ensemble row per value")
    check((rows["20"]["with_verdict"], rows["20"]["failed"], rows["20"]["diverged"]) == ("2", "0", "0"),
          "20 Pa: 2 members with a verdict")
    check((rows["2000"]["diverged"], rows["2000"]["with_verdict"], rows["2000"]["plug_probability_p"])
          == ("2", "0", ""), "2000 Pa: 2 diverged, counted, no probability")
    check((rows["abc"]["failed"], rows["abc"]["failed_seeds"]) == ("2", "1 2"),
          "abc: 2 failed (seeds 1 2), counted")
    with open(os.path.join(out, "members.csv")) as f:
        members = list(csv.DictReader(f))
    check(len(members) == 6 and sorted(m["outcome"] for m in members)
          == ["diverged", "diverged", "failed", "failed", "ok", "ok"], "6 members, each with its outcome")
    check(os.path.getsize(os.path.join(out, "ensemble.png")) > 0, "ensemble.png written")
    check(len(glob.glob(os.path.join(out, "boundary.y_min.pressure=20", "seed=*"))) == 2,
          "members in KEY=VALUE/seed=K folders")
    # the loss curves of the ensembles, median and band (docs/study.md §2d's figures)
    plots = os.path.join(work, "plots")
    r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "tools", "plots", "study.py"), "--ensemble", out,
                        "--out", plots, "--prefix", "sweep"], capture_output=True, text=True)
    print(r.stdout, r.stderr)
    check(r.returncode == 0, f"study.py --ensemble exits 0 (got {r.returncode})")
    for f in ("sweep-loss-rate.png", "sweep-cumulative-loss.png"):
        check(os.path.getsize(os.path.join(plots, f)) > 0, f + " written")
    check("boundary.y_min.pressure=20 (2 members)" not in r.stderr and
          "boundary.y_min.pressure=2000: 2 of 2 members" in r.stderr,
          "the diverged members are left out and said")


def main():
    what = sys.argv[1]
    if what == "stats":
        test_stats()
    elif what in ("resume", "sweep"):
        bridgelb, work = sys.argv[2], sys.argv[3]
        subprocess.run(["rm", "-rf", work], check=True)
        os.makedirs(work)
        (test_resume if what == "resume" else test_sweep)(bridgelb, work)
    else:
        sys.exit(__doc__)
    print("passed")


if __name__ == "__main__":
    main()
