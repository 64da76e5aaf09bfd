#!/usr/bin/env python3
"""The loop identified back from the servo simulator's own runs, over seeds, and the identified
loop's predicted k_max against the simulated loop's.

    scripts/identify_sweep.py --binary build/bin/vergence [--seeds 20] [--noise-px 0.3]
        [--families delay,first-order-lag,first-order-feedforward,second-order]
        [--output reports/identification.md]

Families (each seed draws its parameters from its own random.Random(seed)):
  delay                    the ideal robot, latency 0-120 ms; `identify-loop --model delay`
  first-order-lag          the 140 Hz inner servo's first-order lag without feedforward
                           (`servo --robot-feedforward off`), latency 0-120 ms, tau 5-80 ms;
                           `--model first-order --servo-rate 140`
  first-order-feedforward  the simulator's default first-order response (the command fed
                           forward), the same latency and tau; `--model first-order`
  second-order             latency 0-120 ms, 1.5-5 Hz, damping 0.3-1; `--model second-order`
For each seed: `vergence servo --task square --csv` on the paper's rig at exact calibration with
pixel noise, then `vergence identify-loop --json`. Targets: delay within 5 ms, each response
parameter within 15 %. Then the loop's k_max: predicted by identify-loop (the sampled model at
the identified timing, M = gI, with the identified robot's response at the servo rate the fit
modelled: stability/sampled_plant.h) against the simulated loop's, the
largest gain at which `vergence servo` from 0.2 mm away (same robot, latency, no noise; small
enough that no speed or acceleration limit acts) ends within a fifth of that, by bisection to
0.5 %; target 10 %.

Prints the Markdown report (or writes it to --output). Exits 0; the report says which targets
are met.
"""

import argparse
import concurrent.futures
import json
import pathlib
import random
import subprocess
import sys
import tempfile

SRC = pathlib.Path(__file__).resolve().parent.parent
RIG = "data/rigs/paper.json"
FAMILIES = ["delay", "first-order-lag", "first-order-feedforward", "second-order"]
TICK_MS = 1000 / 140


def draw(family, seed):
    """The truth of one run: latency (s) and the robot's flags and parameters."""
    rng = random.Random(seed)
    lat = rng.uniform(0, 0.12)
    if family == "delay":
        return lat, ["--robot", "ideal"], {}
    if family.startswith("first-order"):
        tau = rng.uniform(0.005, 0.08)
        ff = "off" if family == "first-order-lag" else "on"
        return lat, ["--robot-time-constant", repr(tau), "--robot-feedforward", ff], {"tau": tau}
    hz, zeta = rng.uniform(1.5, 5), rng.uniform(0.3, 1)
    return lat, ["--robot-response", "second-order", "--robot-bandwidth", repr(hz),
                 "--robot-damping", repr(zeta)], {"hz": hz, "zeta": zeta}


def vergence(binary, args):
    return subprocess.run([binary] + args, cwd=SRC, check=True, capture_output=True,
                          text=True).stdout


def simulated_k_max(binary, lat, robot, lo, hi):
    """The largest stable gain of the simulated loop (bisection on the gain)."""
    def stable(k):
        s = json.loads(vergence(binary, [
            "servo", "--estimate", RIG, "--perturb", "inward=0", "--start", "0.0002,0,0", "--goal",
            "0,0,0", "--gain", repr(k), "--duration", "15", "--latency", repr(lat), *robot,
            "--quiet", "--json", "-"]))
        return not s["diverged"] and s["final_position_error_m"] < 0.2 * 0.0002
    if not stable(lo) or stable(hi):
        return float("nan")
    while hi - lo > 0.005 * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def one(binary, family, seed, noise_px, tmp):
    lat, robot, truth = draw(family, seed)
    run, loop = f"{tmp}/{family}{seed}.csv", f"{tmp}/{family}{seed}.json"
    vergence(binary, ["servo", "--estimate", RIG, "--perturb", "inward=0", "--start",
                      "0.03,0.02,-0.02", "--goal", "0,0,0", "--task", "square", "--gain", "2",
                      "--duration", "12", "--noise-px", repr(noise_px), "--seed", str(seed),
                      "--latency", repr(lat), *robot, "--quiet", "--csv", run])
    model = "delay" if family == "delay" else family.split("-order")[0] + "-order"
    extra = [] if family == "delay" else ["--servo-rate", "140"]
    vergence(binary, ["identify-loop", "--log", run, "--model", model, *extra, "--json", loop])
    j = json.load(open(loop))
    f = j["fit"]
    k_pred = j["gain_bounds"]["k_max"]
    k_sim = simulated_k_max(binary, lat, robot, 0.3 * k_pred, 3 * k_pred)
    return {"family": family, "seed": seed, "latency": lat, "truth": truth, "fit": f,
            "warranted": j["model_selection"]["richer_warranted"],
            "chosen_delay": j["gain_bounds"]["latency_s"], "k_pred": k_pred, "k_sim": k_sim}


def estimate(e):
    return "not identifiable" if not e["identifiable"] else "%.3g ± %.2g" % (e["value"], e["std"])


def rel_error(e, truth):
    return abs(e["value"] - truth) / truth if e["identifiable"] else float("inf")


def family_table(family, rows):
    """The Markdown rows of one family and its worst errors."""
    out, worst = [], {"delay": 0.0, "k": 0.0}
    response = {"first-order-lag": [("tau", "time_constant_s", "tau (ms)", 1000)],
                "first-order-feedforward": [("tau", "time_constant_s", "tau (ms)", 1000)],
                "second-order": [("hz", "natural_frequency_hz", "f (Hz)", 1),
                                 ("zeta", "damping", "damping", 1)]}.get(family, [])
    head = "| seed | latency (ms) | delay fitted (ms) | delay used (ms) |"
    for _, _, name, _ in response:
        head += f" {name} | identified |"
    head += " k_max predicted | k_max simulated | k_max error |"
    out += [head, "|" + "---|" * (head.count("|") - 1)]
    identifiable = 0
    for r in rows:
        f, e_d = r["fit"], abs(r["chosen_delay"] - r["latency"])
        worst["delay"] = max(worst["delay"], e_d)
        line = "| %d | %.1f | %.1f ± %.2f | %.1f |" % (
            r["seed"], 1000 * r["latency"], 1000 * f["delay"]["s"],
            1000 * (f["delay"]["std_s"] or 0), 1000 * r["chosen_delay"])
        ok = True
        for key, field, _, scale in response:
            e, t = f[field], r["truth"][key]
            err = rel_error(e, t)
            worst[key] = max(worst.get(key, 0.0), err)
            ok = ok and e["identifiable"]
            shown = dict(e)
            if e["identifiable"]:
                shown = {**e, "value": scale * e["value"], "std": scale * e["std"]}
            line += " %.3g | %s |" % (scale * t, estimate(shown))
        identifiable += ok
        k_err = abs(r["k_pred"] - r["k_sim"]) / r["k_sim"]
        worst["k"] = max(worst["k"], k_err)
        line += " %.3g | %.3g | %.1f %% |" % (r["k_pred"], r["k_sim"], 100 * k_err)
        out.append(line)
    return out, worst, identifiable


def below_tick(rows):
    """The lag runs with tau below one inner-servo tick: the seeds and their errors."""
    out = []
    for r in rows:
        tau = r["truth"]["tau"]
        if 1000 * tau < TICK_MS:
            e = r["fit"]["time_constant_s"]
            out.append("seed %d (tau %.1f ms: %s, delay off by %.1f ms)" % (
                r["seed"], 1000 * tau, "fitted %.1f ms" % (1000 * e["value"]) if
                e["identifiable"] else "not identifiable", 1000 * abs(r["chosen_delay"] -
                                                                     r["latency"])))
    return out


def verdicts(family, worst, identifiable, n):
    """One sentence per family: the targets met or missed, as measured above."""
    def met(ok):
        return "met" if ok else "**missed**"
    d = "delay used within %.2f ms (target 5 ms: %s)" % (1000 * worst["delay"],
                                                  met(worst["delay"] <= 0.005))
    k = "k_max within %.1f %% of the simulated loop's (target 10 %%: %s)" % (
        100 * worst["k"], met(worst["k"] <= 0.10))
    if family == "delay":
        return f"Largest errors: {d}; {k}."
    if family == "first-order-feedforward":
        return (f"tau identifiable in {identifiable} of {n} runs (none expected: it leaves no "
                f"trace). Largest errors: {d}; {k}.")
    names = {"tau": "tau", "hz": "natural frequency", "zeta": "damping"}
    parts = []
    for key in ("tau", "hz", "zeta"):
        if key in worst:
            v = worst[key]
            parts.append("%s %s (target 15 %%: %s)" % (
                names[key], "not identifiable in some runs" if v == float("inf")
                else "within %.1f %%" % (100 * v), met(v <= 0.15)))
    return (f"Response identifiable in {identifiable} of {n} runs. Largest errors: {d}; "
            + "; ".join(parts) + f"; {k}.")


NOTES = {
    "delay": "The ideal robot follows its commands: the delay model is exact, and the predicted "
             "k_max is the sampled model's at the identified latency.",
    "first-order-lag": "The inner servo's first-order lag without feedforward, v = (s - p) / tau "
                       "at each 140 Hz tick (`servo --robot-feedforward off`): tau and the delay "
                       "are identified together. A lag of one tick (%.1f ms) is the same motion "
                       "as one tick of delay, and the fit's range of tau starts there: a tau "
                       "below a tick (an update that overshoots each tick) is outside it, and "
                       "the runs with one are counted apart below. The predicted k_max is the "
                       "sampled model's with the identified lag at the 140 Hz servo (its "
                       "continuous equivalent and half a tick of latency) where the lag is "
                       "warranted, the delay model's otherwise." % TICK_MS,
    "first-order-feedforward": "The simulator's default first-order response feeds the command "
                               "forward, v = u + (s - p) / tau: the error s - p stays zero while "
                               "no limit acts, so tau leaves no trace in the motion and is not "
                               "identifiable from any run (docs/method.md, section 12a); the "
                               "delay model is chosen, and its k_max is the sampled model's at "
                               "that delay with the 140 Hz servo's half tick of latency.",
    "second-order": "The second-order response shapes the motion: frequency and damping are "
                    "identified with the delay. The predicted k_max is the sampled model's "
                    "with the identified response at the 140 Hz servo (its continuous "
                    "equivalent and half a tick of latency).",
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--noise-px", type=float, default=0.3)
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--output", help="write the Markdown report here (default: print it)")
    a = ap.parse_args()
    binary = str(pathlib.Path(a.binary).resolve())
    families = a.families.split(",")
    for f in families:
        if f not in FAMILIES:
            sys.exit(f"identify_sweep.py: unknown family '{f}' (expected {', '.join(FAMILIES)})")
    with tempfile.TemporaryDirectory() as tmp, \
            concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        jobs = [pool.submit(one, binary, f, s, a.noise_px, tmp)
                for f in families for s in range(1, a.seeds + 1)]
        results = [j.result() for j in jobs]
    cmd = "scripts/identify_sweep.py --binary build/bin/vergence"
    if a.output:
        cmd += " --output " + a.output
    md = [f"# The loop identified from the simulator's own runs", "",
          f"Generated by `{cmd}` (seeds 1-{a.seeds} per family, {a.noise_px} px of pixel noise).",
          "",
          "Each run: `vergence servo --task square` (12 s, gain 2, the paper's rig at exact "
          "calibration, the 140 Hz inner servo or the ideal robot) with a latency and robot drawn "
          "per seed, then `vergence identify-loop` on its trajectory CSV. Targets: the delay "
          "within 5 ms and each response parameter within 15 %; the identified loop's predicted "
          "k_max (identify-loop's, the sampled model at the identified timing and robot "
          "response with M = gI) "
          "within 10 % of the simulated loop's own, found by bisecting the gain of `vergence "
          "servo` runs from 0.2 mm away (stable: within a fifth of that after 15 s). The delay "
          "used is the chosen model's: the richer fit's where it is warranted (its response "
          "identifiable and its AIC lower), the delay model's otherwise. The servo CSV's robot "
          "point is the simulator's true position: the pixel noise reaches the fit through the "
          "commands it perturbs (which excite the response), not as noise on the measured "
          "point, so the fits are near exact and their sigma is tiny where the model is the "
          "simulator's.", ""]
    for f in families:
        rows = [r for r in results if r["family"] == f]
        table, _, _ = family_table(f, rows)
        md += [f"## {f}", "", NOTES[f], "", *table, ""]
        inside = rows
        if f == "first-order-lag":
            inside = [r for r in rows if 1000 * r["truth"]["tau"] >= TICK_MS]
            below = below_tick(rows)
            if below:
                md += ["Below one tick, outside the range: " + "; ".join(below) + ".", ""]
            md += ["Over the %d runs with tau of at least one tick:" % len(inside), ""]
        _, worst, identifiable = family_table(f, inside)
        md += [verdicts(f, worst, identifiable, len(inside)), ""]
    text = "\n".join(md)
    if a.output:
        pathlib.Path(a.output).write_text(text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
