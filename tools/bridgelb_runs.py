"""Running bridgelb cases as members of a sweep or an ensemble, and what their summaries say.

The one implementation behind tools/sweep (one case over values of a key) and tools/ensemble
(one case over seeds, dem.seed): a member is one `bridgelb run` in its own folder; it is
finished when its `*_summary.json` says it ended (any status but a stop by a signal), so a
killed sweep or ensemble run again skips its finished members, resumes a member killed midway
from its newest checkpoint when it has one, and reruns the others. Per case the ensemble
statistics are: plug and bridge probability with 95 % Wilson score intervals, first-bridge time
and depth, spurt loss and Q/Q0 at stated V/V_f (median and interquartile range); failed and
diverged members are counted beside them, never in them.
"""
import concurrent.futures
import csv
import glob
import json
import math
import os
import subprocess
import sys
import threading
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
DEFAULT_BRIDGELB = os.path.join(ROOT, "build", "bridgelb")
# z of the two-sided 95 % interval: the 0.975 quantile of the standard normal.
Z95 = 1.959963984540054


# --- statistics -------------------------------------------------------------------------------

def wilson(k, n, z=Z95):
    """Wilson (1927) score interval of a binomial proportion k/n, without continuity correction
    (Newcombe 1998, method 3): (p + z²/2n ± z √(p(1-p)/n + z²/4n²)) / (1 + z²/n).
    Returns (p, low, high); (None, None, None) for n = 0."""
    if n <= 0:
        return None, None, None
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # At k = 0 or k = n the bound is exactly 0 or 1; round-off must not cross it.
    return p, (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def quantile(values, q):
    """The q-quantile by linear interpolation between order statistics (position (n-1)q, as
    numpy's default); None for no values."""
    xs = sorted(values)
    if not xs:
        return None
    h = (len(xs) - 1) * q
    lo = math.floor(h)
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (h - lo) * (xs[hi] - xs[lo])


def median_iqr(values):
    """{"n", "median", "q1", "q3"} of the finite values."""
    xs = [v for v in values if isinstance(v, (int, float)) and math.isfinite(v)]
    return {"n": len(xs), "median": quantile(xs, 0.5), "q1": quantile(xs, 0.25),
            "q3": quantile(xs, 0.75)}


# --- members ----------------------------------------------------------------------------------

def folder_name(key, value):
    return "".join(c if c.isalnum() or c in "._-+=" else "_" for c in f"{key}={value}")


def find_summary(folder):
    """The run's summary JSON in folder, or None."""
    found = sorted(glob.glob(os.path.join(folder, "*_summary.json")))
    if not found:
        return None
    # One run writes one summary; more than one means stale files: take the newest.
    return max(found, key=os.path.getmtime)


def read_summary(folder):
    path = find_summary(folder)
    if not path:
        return None, None
    try:
        with open(path) as f:
            return path, json.load(f)
    except (OSError, ValueError):
        return path, None  # cut short: the run did not end


def ended(summary):
    """Has the run this summary belongs to ended? Every status but a stop by a signal (which
    leaves a checkpoint to continue from) is an end; a summary without a status (fluid, dem
    modes) is written at the end."""
    if summary is None:
        return False
    return not str(summary.get("status", "")).startswith("stopped by SIG")


def newest_checkpoint(folder):
    found = [f for f in glob.glob(os.path.join(folder, "checkpoints", "*.h5"))]
    return max(found, key=os.path.getmtime) if found else None


def flatten(obj, prefix="", out=None):
    out = {} if out is None else out
    if isinstance(obj, dict):
        for k, v in obj.items():
            flatten(v, f"{prefix}{k}.", out)
        return out
    name = prefix[:-1]
    if isinstance(obj, bool):
        out[name] = int(obj)  # 1/0: numeric in every CSV reader
    elif isinstance(obj, (int, float, str)) or obj is None:
        out[name] = "" if obj is None else obj
    return out


class Member:
    """One run of a case: its overrides (the swept key's value, the seed, the fixed --set
    list) and its folder."""

    def __init__(self, case, folder, sets, key=None, value=None, seed=None):
        self.case, self.folder, self.key, self.value, self.seed = case, folder, key, value, seed
        self.sets = list(sets)
        if key is not None:
            self.sets.append(f"{key}={value}")
        if seed is not None:
            self.sets.append(f"dem.seed={seed}")
        self.record = {}

    def identity(self):
        """What makes two runs the same member: the case file and the overrides."""
        return {"case": case_identity(self.case), "sets": self.sets}

    def command(self, bridgelb, threads, restart=None):
        cmd = [bridgelb, "run", self.case]
        for s in self.sets:
            cmd += ["--set", s]
        cmd += ["--out", self.folder, "--quiet"]
        if threads:
            cmd += ["--threads", str(threads)]
        if restart:
            cmd += ["--restart", restart]
        return cmd


def member_state(m):
    """'finished' (its summary says it ended), 'resumable' (a checkpoint to continue from) or
    'todo'."""
    _, summary = read_summary(m.folder)
    if ended(summary):
        return "finished"
    return "resumable" if newest_checkpoint(m.folder) else "todo"


def recorded(m):
    try:
        with open(os.path.join(m.folder, "member.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def case_identity(case):
    """A case file as a member's identity: its path in this repository when it is one of the
    repository's (so members kept in the repository match in any checkout), else absolute."""
    path = os.path.abspath(case)
    rel = os.path.relpath(path, REPOSITORY)
    return path if rel.startswith("..") else rel


def same_identity(recorded_identity, identity):
    """Whether a recorded identity is this member's; a record written with the case's absolute
    path (before case_identity, or in another checkout) matches the same repository case."""
    if recorded_identity == identity:
        return True
    case = recorded_identity.get("case", "")
    return (recorded_identity.get("sets") == identity["sets"] and os.path.isabs(case)
            and not os.path.isabs(identity["case"])
            and case.endswith(os.sep + identity["case"]))


def check_same_member(m):
    """A folder that holds a run of other overrides is not this member: refuse, naming both."""
    rec = recorded(m)
    if rec and rec.get("identity") and not same_identity(rec["identity"], m.identity()):
        raise SystemExit(f"{m.folder} holds a run of {rec['identity']}, not of {m.identity()}: "
                         "give another --out, or --rerun to replace it")


def run_member(m, bridgelb, threads, rerun=False, log=print):
    """Runs m unless it has finished (or rerun); resumes it from its newest checkpoint when a
    run was killed midway. Returns its record (also written to FOLDER/member.json)."""
    os.makedirs(m.folder, exist_ok=True)
    state = "todo" if rerun else member_state(m)
    if state == "finished":
        rec = recorded(m) or {}
        rec.update({"identity": m.identity(), "skipped": True})
        m.record = rec
        log(f"  {m.folder}: finished before, not rerun")
        return rec
    restart = newest_checkpoint(m.folder) if state == "resumable" else None
    if not restart:
        # A stale summary (a stopped run's) must not be read as this run's.
        for f in glob.glob(os.path.join(m.folder, "*_summary.json")):
            os.remove(f)
    cmd = m.command(bridgelb, threads, restart)
    log("$ " + " ".join(cmd))
    t0 = time.monotonic()
    with open(os.path.join(m.folder, "member-run.log"), "a") as out:
        p = subprocess.run(cmd, stdout=out, stderr=subprocess.PIPE, text=True)
        out.write(p.stderr)
    if restart and p.returncode == 2:
        # The checkpoint was refused (another case, a cut file): run the member afresh.
        log(f"  {m.folder}: restart from {restart} refused, running afresh")
        for f in glob.glob(os.path.join(m.folder, "*_summary.json")):
            os.remove(f)
        cmd = m.command(bridgelb, threads)
        with open(os.path.join(m.folder, "member-run.log"), "a") as out:
            p = subprocess.run(cmd, stdout=out, stderr=subprocess.PIPE, text=True)
            out.write(p.stderr)
        restart = None
    wall = time.monotonic() - t0
    tail = "\n".join(p.stderr.strip().splitlines()[-5:])
    if p.returncode != 0:
        log(f"  {m.folder}: exit {p.returncode}: {tail}")
    rec = {"identity": m.identity(), "command": cmd, "rc": p.returncode, "error": tail,
           "wall_s": wall, "resumed_from": restart, "skipped": False}
    with open(os.path.join(m.folder, "member.json"), "w") as f:
        json.dump(rec, f, indent=2)
    m.record = rec
    return rec


def run_members(members, bridgelb, threads, jobs, rerun=False, dry_run=False):
    """Runs the members, `jobs` at a time."""
    lock = threading.Lock()

    def log(msg):
        with lock:
            print(msg, flush=True)

    if dry_run:
        for m in members:
            state = "todo" if rerun else member_state(m)
            restart = newest_checkpoint(m.folder) if state == "resumable" else None
            print(("(finished) " if state == "finished" else "$ ") +
                  " ".join(m.command(bridgelb, threads, restart)))
        return
    for m in members:
        if not rerun:
            check_same_member(m)
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        for f in concurrent.futures.as_completed(
                [pool.submit(run_member, m, bridgelb, threads, rerun, log) for m in members]):
            f.result()


def outcome(m):
    """The member as the ensemble counts it: its summary and whether it gave a verdict ('ok'),
    diverged, failed (the run exited without an ended summary: bad input, a crash), or is
    unfinished (no exit recorded: not run yet, running, or killed; --collect-only while a sweep
    is under way). Unfinished members are counted apart, not as failures."""
    path, summary = read_summary(m.folder)
    rec = m.record or recorded(m) or {}
    rc = rec.get("rc", "missing" if not ended(summary) else None)
    if ended(summary) and summary.get("status") == "diverged":
        kind = "diverged"
    elif ended(summary) and rc in (0, None):
        kind = "ok"
    elif not ended(summary) and "rc" not in rec:
        kind = "unfinished"
    else:
        kind = "failed"
    return {"key": m.key, "value": m.value, "seed": m.seed, "folder": m.folder, "rc": rc,
            "outcome": kind, "error": rec.get("error", ""), "wall_s": rec.get("wall_s"),
            "resumed_from": rec.get("resumed_from"), "summary_file": path, "summary": summary}


# --- an ensemble's verdict --------------------------------------------------------------------

def _get(d, *path):
    for p in path:
        if not isinstance(d, dict) or p not in d:
            return None
        d = d[p]
    return d


def ensemble_stats(outcomes):
    """Per case: counts, plug and bridge probability (Wilson 95 %) over the members with a
    verdict, first-bridge time and depth over those that bridged, spurt loss over those that
    plugged, Q/Q0 at each reported V/V_f over those that lost that much."""
    ok = [o for o in outcomes if o["outcome"] == "ok"]
    with_study = [o for o in ok if isinstance(_get(o["summary"], "study"), dict)]
    n = len(with_study)
    plugged = [o for o in with_study if _get(o["summary"], "study", "plugged")]
    bridged = [o for o in with_study if _get(o["summary"], "study", "first_bridge_time_s") is not None]
    p, lo, hi = wilson(len(plugged), n)
    bp, blo, bhi = wilson(len(bridged), n)
    q_at = {}
    for o in with_study:
        for e in _get(o["summary"], "study", "q_ratio_at_passed_ratio") or []:
            q_at.setdefault(e["passed_ratio"], []).append(e["q_ratio"])
    walls = [o["wall_s"] for o in outcomes if isinstance(o["wall_s"], (int, float))]
    ends = {}
    for o in ok:
        c = _get(o["summary"], "end", "criterion") or o["summary"].get("status", "?")
        ends[c] = ends.get(c, 0) + 1
    return {
        "members": len(outcomes),
        "ok": len(ok),
        "with_verdict": n,
        "diverged": sum(o["outcome"] == "diverged" for o in outcomes),
        "failed": sum(o["outcome"] == "failed" for o in outcomes),
        "failed_seeds": [o["seed"] for o in outcomes if o["outcome"] in ("failed", "diverged")],
        "unfinished": sum(o["outcome"] == "unfinished" for o in outcomes),
        "unfinished_seeds": [o["seed"] for o in outcomes if o["outcome"] == "unfinished"],
        "ended_by": ends,
        "plugged": len(plugged),
        "plug_probability": {"p": p, "low": lo, "high": hi},
        "bridged": len(bridged),
        "bridge_probability": {"p": bp, "low": blo, "high": bhi},
        "first_bridge_time_s": median_iqr(
            [_get(o["summary"], "study", "first_bridge_time_s") for o in bridged]),
        "first_bridge_depth_m": median_iqr(
            [_get(o["summary"], "study", "first_bridge_distance_m") for o in bridged]),
        "spurt_loss_ratio": median_iqr(
            [_get(o["summary"], "study", "spurt_loss_ratio") for o in with_study]),
        "q_ratio_at_passed_ratio": [dict({"passed_ratio": v}, **median_iqr(xs))
                                    for v, xs in sorted(q_at.items())],
        "member_wall_s": dict(median_iqr(walls), total=sum(walls) if walls else None,
                              max=max(walls) if walls else None),
    }


def stats_row(key, value, st):
    """One CSV row of an ensemble's statistics."""
    row = {"key": key or "", "value": "" if value is None else value}
    for k in ("members", "ok", "with_verdict", "diverged", "failed", "unfinished", "plugged", "bridged"):
        row[k] = st[k]
    row["failed_seeds"] = " ".join(str(s) for s in st["failed_seeds"])
    row["unfinished_seeds"] = " ".join(str(s) for s in st["unfinished_seeds"])
    for name in ("plug_probability", "bridge_probability"):
        for part in ("p", "low", "high"):
            row[f"{name}_{part}"] = st[name][part]
    for name in ("first_bridge_time_s", "first_bridge_depth_m", "spurt_loss_ratio"):
        for part in ("median", "q1", "q3"):
            row[f"{name}_{part}"] = st[name][part]
    for e in st["q_ratio_at_passed_ratio"]:
        for part in ("n", "median", "q1", "q3"):
            row[f"q_ratio_at_{e['passed_ratio']:g}_{part}"] = e[part]
    row["member_wall_s_median"] = st["member_wall_s"]["median"]
    row["member_wall_s_max"] = st["member_wall_s"]["max"]
    row["member_wall_s_total"] = st["member_wall_s"]["total"]
    return {k: ("" if v is None else v) for k, v in row.items()}


def write_csv(path, rows):
    columns = []
    for row in rows:
        columns += [c for c in row if c not in columns]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="")
        w.writeheader()
        w.writerows(rows)


def write_members(out, name, outcomes):
    """NAME.json (one object per member, its summary included) and NAME.csv (one row per
    member: the summary flattened to dotted names; lists left out)."""
    with open(os.path.join(out, name + ".json"), "w") as f:
        json.dump(outcomes, f, indent=2)
    flat = [dict({"key": o["key"] or "", "value": "" if o["value"] is None else o["value"],
                  "seed": "" if o["seed"] is None else o["seed"], "folder": o["folder"],
                  "rc": "" if o["rc"] is None else o["rc"], "outcome": o["outcome"],
                  "wall_s": "" if o["wall_s"] is None else o["wall_s"],
                  "error": (o["error"] or "").replace("\n", " | ")},
                 **flatten(o["summary"] or {})) for o in outcomes]
    write_csv(os.path.join(out, name + ".csv"), flat)


def plot_ensembles(path, case, key, cases):
    """Plug and bridge probability against the swept value (or the case alone), each with its
    95 % Wilson interval as bars; members without a verdict are noted under each point."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [str(c["value"]) if c["value"] is not None else os.path.basename(case) for c in cases]
    try:
        xs = [float(c["value"]) for c in cases]
        numeric = key is not None
    except (TypeError, ValueError):
        numeric = False
    if not numeric:
        xs = list(range(len(cases)))
    span = (max(xs) - min(xs)) if len(xs) > 1 and max(xs) > min(xs) else 1.0
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for name, label, shift, marker in (("plug_probability", "plugged", -0.01, "o"),
                                       ("bridge_probability", "bridged", 0.01, "s")):
        px, py, lo, hi = [], [], [], []
        for x, c in zip(xs, cases):
            pr = c["stats"][name]
            if pr["p"] is None:
                continue
            px.append(x + shift * span), py.append(pr["p"])
            lo.append(pr["p"] - pr["low"]), hi.append(pr["high"] - pr["p"])
        if px:
            ax.errorbar(px, py, yerr=[lo, hi], fmt=marker + "-" if numeric else marker,
                        capsize=4, label=f"{label} (95 % Wilson interval)")
    for x, c in zip(xs, cases):
        st = c["stats"]
        note = f"{st['with_verdict']}/{st['members']}"
        if st["diverged"] or st["failed"]:
            note += f"\n{st['diverged']} diverged, {st['failed']} failed"
        if st["unfinished"]:
            note += f"\n{st['unfinished']} unfinished"
        ax.annotate(note, (x, -0.02), ha="center", va="top", fontsize=7)
    ax.set_ylim(-0.25, 1.05)
    ax.set_xlim(min(xs) - 0.15 * span, max(xs) + 0.15 * span)
    ax.set_ylabel("probability")
    ax.set_xlabel(key or "case")
    if not numeric:
        ax.set_xticks(xs)
        ax.set_xticklabels(labels)
    ax.set_title(f"{os.path.basename(case)}: members with a verdict / members", fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def print_table(key, cases):
    for c in cases:
        st = c["stats"]
        head = f"{key}={c['value']}" if key else "case"
        pp, bp = st["plug_probability"], st["bridge_probability"]

        def pr(x):
            return "n/a" if x["p"] is None else f"{x['p']:.2f} [{x['low']:.2f}, {x['high']:.2f}]"

        print(f"{head}: {st['members']} members, {st['with_verdict']} with a verdict, "
              f"{st['diverged']} diverged, {st['failed']} failed, {st['unfinished']} unfinished; "
              f"plugged {st['plugged']}: {pr(pp)}; "
              f"bridged {st['bridged']}: {pr(bp)}")


def run_ensembles(case, key, values, seeds, sets, out, bridgelb, threads, jobs, rerun=False,
                  collect_only=False, dry_run=False, plot=True):
    """A sweep of ensembles (key None: one case): runs every member (value × seed) `jobs` at a
    time, then writes OUT/ensemble.json, ensemble.csv (one row per value), members.json,
    members.csv (one row per member) and ensemble.png. Returns the process exit status: 0, or 1
    when a member failed or diverged."""
    cases = []
    members = []
    for value in (values if key is not None else [None]):
        base = out if key is None else os.path.join(out, folder_name(key, value))
        ms = [Member(case, os.path.join(base, f"seed={s}"), sets, key, value, s) for s in seeds]
        cases.append({"value": value, "members": ms})
        members += ms
    t0 = time.monotonic()
    if not collect_only:
        # Seed by seed across the values, so that a sweep stopped midway (or accumulated over
        # several sittings) holds the same seeds at every value.
        by_seed = [c["members"][k] for k in range(len(seeds)) for c in cases]
        run_members(by_seed, bridgelb, threads, jobs, rerun, dry_run)
    if dry_run:
        return 0
    wall = time.monotonic() - t0
    os.makedirs(out, exist_ok=True)
    all_outcomes = []
    for c in cases:
        oc = [outcome(m) for m in c["members"]]
        c["stats"] = ensemble_stats(oc)
        all_outcomes += oc
    report = {"case": case, "key": key, "seeds": list(seeds), "set": list(sets),
              "jobs": jobs, "threads": threads, "wall_s_this_invocation": wall,
              "members_run_now": sum(1 for m in members if m.record and not m.record.get("skipped")),
              "cases": [{"value": c["value"], "folder": os.path.dirname(c["members"][0].folder),
                         **c["stats"]} for c in cases]}
    with open(os.path.join(out, "ensemble.json"), "w") as f:
        json.dump(report, f, indent=2)
    write_csv(os.path.join(out, "ensemble.csv"), [stats_row(key, c["value"], c["stats"]) for c in cases])
    write_members(out, "members", all_outcomes)
    if plot:
        plot_ensembles(os.path.join(out, "ensemble.png"), case, key, cases)
    print_table(key, cases)
    print(f"wrote {out}/ensemble.json, ensemble.csv, members.json, members.csv"
          + (", ensemble.png" if plot else "") +
          f"; {report['members_run_now']} members run now in {wall:.1f} s")
    return 0 if all(o["outcome"] in ("ok", "unfinished") for o in all_outcomes) else 1


def common_arguments(ap):
    """The options tools/sweep and tools/ensemble share."""
    ap.add_argument("--set", action="append", default=[],
                    help="a fixed override for every run (repeatable)")
    ap.add_argument("--out", help="output folder")
    ap.add_argument("--bridgelb", default=DEFAULT_BRIDGELB)
    ap.add_argument("--threads", type=int, default=None,
                    help="threads per run (default: all cores for one job at a time; with --jobs J "
                         "the cores / J)")
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time (default 1)")
    ap.add_argument("--rerun", action="store_true",
                    help="run every member again, finished or not")
    ap.add_argument("--collect-only", action="store_true",
                    help="rebuild the reports from the folders already there, without running")
    ap.add_argument("--dry-run", action="store_true", help="print the commands only")


def threads_for(args):
    if args.threads is not None:
        return args.threads
    return 0 if args.jobs <= 1 else max(1, (os.cpu_count() or 1) // args.jobs)


def check_executable(ap, args):
    if not args.collect_only and not args.dry_run and not os.access(args.bridgelb, os.X_OK):
        ap.error(f"{args.bridgelb} is not an executable: build it (cmake --build build --target "
                 "bridgelb) or give --bridgelb")


def parse_seeds(ap, args):
    if args.seeds is None:
        return None
    if args.seeds < 1:
        ap.error(f"--seeds must be at least 1 (got {args.seeds})")
    return list(range(args.seed_start, args.seed_start + args.seeds))


if __name__ == "__main__":
    sys.exit("bridgelb_runs.py is the library of tools/sweep and tools/ensemble; run those")
