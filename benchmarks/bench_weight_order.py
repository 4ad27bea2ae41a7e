"""Where synthesis stops giving a verified answer as the weights' order grows.

Run:  python benchmarks/bench_weight_order.py [--method hinf|musyn] [--orders 2 10 20 30 36 45]

The flagship recipe (designs/chen2009_mu.yaml, quick mode, no simulation) with its control
weight W1 multiplied by ((s+2)/(s+1))^n: a biproper factor whose gain stays between 1 and
2^n, so the design problem is the same for every n and only its size grows.  The recipe
schema's limits (MAX_WEIGHT_ORDER, MAX_AUGMENTED_ORDER and the 1e12 coefficient bound in
magrobust/recipes/schema.py) are bypassed here (``model_copy`` does not validate) so that
the solvers themselves are measured.  One row per n: augmented-plant states, γ (hinf) or
certified μ (musyn), wall time, or the error.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from magrobust.errors import MagrobustError
from magrobust.pipeline.run import run_design
from magrobust.recipes import parse_recipe

FLAGSHIP = Path(__file__).resolve().parents[1] / "designs" / "chen2009_mu.yaml"
W1 = "(67.003*s + 0.2680)/(s + 0.4)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", choices=("hinf", "musyn"), default="hinf")
    parser.add_argument("--orders", type=int, nargs="+", default=[2, 10, 20, 30, 36, 45])
    args = parser.parse_args()
    text = FLAGSHIP.read_text(encoding="utf-8")
    if args.method == "hinf":
        musyn = "  method: musyn\n  options:\n    max_iter: 20\n"
        assert musyn in text, "the flagship's synthesis section changed"
        text = text.replace(musyn, "  method: hinf\n  options:\n")
    base = parse_recipe(text, file=str(FLAGSHIP))
    print(f"{'n':>3} {'states':>6} {'answer':>12} {'seconds':>8}  note")
    for n in args.orders:
        weight = f"{W1}*((s+2)/(s+1))^{n}"
        recipe = base.model_copy(update={"weights": base.weights.model_copy(update={"W1": weight})})
        start = time.perf_counter()
        try:
            run = run_design(recipe, quick=True, progress=False, simulate=False)
        except (MagrobustError, ValueError) as error:
            note = f"{type(error).__name__}: {' '.join(str(error).split())[:70]}"
            print(f"{n:>3} {'':>6} {'':>12} {time.perf_counter() - start:8.1f}  {note}")
            continue
        s = run.synthesis
        answer = s.mu_peak if args.method == "musyn" else s.gamma
        states = run.augmented_plant.system.nstates
        print(f"{n:>3} {states:>6} {answer:12.6f} {time.perf_counter() - start:8.1f}")


if __name__ == "__main__":
    main()
