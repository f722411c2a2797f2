"""Calibrated priors: per-predicate base rates estimated from recorded rounds.

Carnap's lambda-gamma system gives type i the prior weight gamma_i instead of 1/K; here
gamma_i is the product of per-slot base rates (probability-model.md section 9.3). The rate of
an observable P is estimated from the full-information scenes of recorded rounds with Laplace's
rule: (reported true + 1) / (groundings of fitting sorts + 2), over the entities (monadic) or
ordered pairs of distinct entities (dyadic) whose sorts fit P's arguments; a predicate no round
can ground keeps 1/2. The file records where its numbers came from (each round's path and
SHA-256), so a prior can be traced and regenerated.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Sequence
from pathlib import Path

from golsc_rules.closure.engine import Engine
from golsc_rules.comm.fusion import fuse
from golsc_rules.inductive.model import Prior
from golsc_rules.ir.rounds import Round
from golsc_rules.ir.vocabulary import Vocabulary

FORMAT = 1


def base_rates(engine: Engine, vocab: Vocabulary, rounds: Sequence[Round]) -> dict[str, float]:
    """Laplace-smoothed rates of every observable predicate over the rounds' full scenes."""
    true: dict[str, int] = {}
    total: dict[str, int] = {}
    for rnd in rounds:
        facts = fuse(engine, rnd.sources()).facts
        reported = {(f.atom.pred, f.atom.args) for f in facts if not f.negated}
        sorts = rnd.sorts
        for name, pred in sorted(vocab.predicates.items()):
            if not pred.observable:
                continue
            for args in _groundings(pred.sorts, sorts, vocab):
                total[name] = total.get(name, 0) + 1
                true[name] = true.get(name, 0) + ((name, args) in reported)
    return {p: (true[p] + 1) / (total[p] + 2) for p in sorted(total)}


def _groundings(arg_sorts: tuple[str, ...], sorts: dict[str, str], vocab: Vocabulary
                ) -> list[tuple[str, ...]]:
    pools = [[e for e, s in sorted(sorts.items()) if vocab.is_subsort(s, want)]
             for want in arg_sorts]
    return [args for args in itertools.product(*pools) if len(set(args)) == len(args)]


def priors_json(rates: dict[str, float], paths: Sequence[Path], base: Prior) -> dict:
    """The priors file: the hyperparameters, the rates, and where they came from."""
    return {"format": FORMAT, "prior": "calibrated", "lambda": base.lam, "a": base.a,
            "b": base.b, "method": "Laplace-smoothed per-predicate base rates over the "
            "full-information scenes of the rounds (golsc-rules calibrate)",
            "source": [{"path": p.as_posix(), "sha256": hashlib.sha256(p.read_bytes()).hexdigest()}
                       for p in paths],
            "rates": rates}


def load_priors(path: Path) -> Prior:
    """A priors file as a `Prior`; ValueError with what is wrong."""
    data = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or data.get("format") != FORMAT \
            or not isinstance(data.get("rates"), dict):
        raise ValueError(f"{path}: not a priors file of format {FORMAT} "
                         "(make one with `golsc-rules calibrate ROUNDS... -o priors.json`)")
    rates = {str(k): float(v) for k, v in data["rates"].items()}
    bad = [k for k, v in rates.items() if not 0.0 < v < 1.0]
    if bad:
        raise ValueError(f"{path}: rates must lie strictly between 0 and 1: {', '.join(bad)}")
    return Prior("calibrated", float(data.get("lambda", 2.0)), float(data.get("a", 1.0)),
                 float(data.get("b", 1.0)), rates,
                 tuple(s.get("path", "") for s in data.get("source", [])))
