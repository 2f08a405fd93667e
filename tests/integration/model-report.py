# SPDX-License-Identifier: MIT
#
# The shipped model's training report holds what DESIGN.md's `prim train --report` promises for
# Fig. 4, held out both ways: q and q_centred by folds of whole actors, q_take and
# q_centred_take by folds of whole takes, each an array of Q at 1..8 sources for every method
# and set; `curves` says how, and every take that gave actions is out in exactly one fold of
# each grouping (takes[].curve_folds), all takes of an actor in the same actor fold. The three
# methods are compared like for like: the same trials learned from, the same trials scored.
# Usage: model-report.py SOURCE_ROOT
import json
import math
import sys

root = sys.argv[1]
report = json.load(open(f"{root}/models/default.json"))["report"]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


for key in ("q", "q_centred", "q_take", "q_centred_take"):
    for method in ("pca", "anechoic", "constrained"):
        for subset in ("action1", "all"):
            v = report.get(key, {}).get(method, {}).get(subset)
            check(isinstance(v, list) and len(v) == 8, f"{key}.{method}.{subset}: 8 values")
            if isinstance(v, list):
                check(all(isinstance(x, float) and math.isfinite(x) and x <= 1.0 for x in v),
                      f"{key}.{method}.{subset}: finite Q <= 1")
                # PCA with more components never fits worse on the same trials.
                if method == "pca":
                    check(all(b >= a - 1e-12 for a, b in zip(v, v[1:])),
                          f"{key}.pca.{subset}: rising with k")

curves = report.get("curves", {})
cut = [t for t in report["takes"] if sum(t["actions"].values()) > 0]
instances = {"action1": sum(t["actions"]["step"] for t in cut),
             "all": sum(sum(t["actions"].values()) for t in cut)}
for key, held in (("q", "actor"), ("q_take", "take")):
    plan = curves.get(key, {})
    check(plan.get("held_out") == held, f"curves.{key}.held_out is {held}")
    folds = plan.get("folds", 0)
    check(isinstance(folds, int) and folds >= 2, f"curves.{key}.folds >= 2")
    seen = [t.get("curve_folds", {}).get(key) for t in cut]
    check(all(isinstance(f, int) and 0 <= f < folds for f in seen),
          f"takes[].curve_folds.{key}: every take with actions in one of {folds} folds")
    check(sorted(set(seen)) == list(range(folds)), f"curves.{key}: no empty fold")
    # Every method learns from the same trials and is scored on the same trials.
    per_train = plan.get("train_trials_per_fold", 0)
    per_test = plan.get("scored_per_fold", 0)
    for subset in ("action1", "all"):
        n = plan.get("trained", {}).get(subset, -1)
        check(0 < n <= per_train * folds, f"curves.{key}.trained.{subset} in 1..{per_train * folds}")
        n = plan.get("scored", {}).get(subset, -1)
        check(0 < n <= min(per_test * folds, instances[subset]),
              f"curves.{key}.scored.{subset} in 1..{per_test * folds}")
    for method in ("pca", "constrained", "anechoic"):
        check(isinstance(plan.get(method, {}).get("held_out_fit"), str),
              f"curves.{key}.{method}.held_out_fit says what is fitted on a held-out trial")
    check("held-out trial" in plan.get("anechoic", {}).get("held_out_fit", ""),
          f"curves.{key}.anechoic.held_out_fit says its delays are fitted on the held-out trial")
    # The same trials give every method and source count the same energies, so
    # (1 - Q) / (1 - Q_centred) = |X - m|^2 / |R|^2 is one number for the whole grouping and set.
    centred = "q_centred" if key == "q" else "q_centred_take"
    for subset in ("action1", "all"):
        ratios = []
        for method in ("pca", "anechoic", "constrained"):
            q = report.get(key, {}).get(method, {}).get(subset) or []
            qc = report.get(centred, {}).get(method, {}).get(subset) or []
            ratios += [(1 - a) / (1 - b) for a, b in zip(q, qc) if b < 1]
        check(len(ratios) == 24 and max(ratios) - min(ratios) <= 1e-4 * max(ratios),
              f"{key} and {centred}.{subset}: every method scored on the same trials "
              f"(energy ratios {min(ratios, default=0):.6f}..{max(ratios, default=0):.6f})")

actor_fold = {}
for t in cut:
    f = t.get("curve_folds", {}).get("q")
    check(actor_fold.setdefault(t["actor"], f) == f, f"{t['actor']}: one actor fold")
check(all(t.get("curve_folds") is None for t in report["takes"] if t not in cut),
      "takes without actions are in no fold")
check("take" in report.get("q_kind", "") and "actor" in report.get("q_kind", ""),
      "q_kind names both groupings")

# The paper's 95.6 % like for like: one actor's straight steps, in-sample and each take held out,
# beside the pooled figure of all actions with each actor held out.
like = report.get("like_for_like", {})
check(like.get("paper", {}).get("q") == 0.956, "like_for_like.paper: the paper's 95.6 %")
check("straight" in like.get("kind", "") and "held out" in like.get("kind", ""),
      "like_for_like.kind says how the rows were made")
check(like.get("pooled", {}).get("q") == report["chosen"]["all"]["q"],
      "like_for_like.pooled is the chosen model's Q, each actor held out")
actors = like.get("actors", [])
names = {t["actor"] for t in report["takes"]}
check(len(actors) >= 2 and all(a.get("actor") in names for a in actors),
      "like_for_like.actors: at least two of the report's actors")
steps = {}
for t in cut:
    steps[t["actor"]] = steps.get(t["actor"], 0) + t["actions"]["step"]
for a in actors:
    name = a.get("actor")
    check(3 < a.get("instances", 0) <= steps.get(name, 0),
          f"like_for_like {name}: more straight steps than sources, no more than its steps")
    q_in, q_out = a.get("q_train"), a.get("q_take")
    check(isinstance(q_in, float) and 0.0 < q_in <= 1.0, f"like_for_like {name}: q_train a Q")
    # Held out by take exists where there is a take to hold out and others to learn from; a
    # fit never scores better on unseen takes than on its own trials by more than noise.
    if a.get("takes", 0) >= 3:
        check(isinstance(q_out, float) and 0.0 < q_out <= q_in + 0.01,
              f"like_for_like {name}: q_take a Q no better than in-sample")

for f in failures:
    print(f"FAIL: {f}", file=sys.stderr)
if not failures:
    print("models/default.json: Fig. 4 curves by actor and by take folds, as described, and "
          "the paper's Q like for like", file=sys.stderr)
sys.exit(1 if failures else 0)
