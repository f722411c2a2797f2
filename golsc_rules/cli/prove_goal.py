"""`golsc-rules prove --facts SCENE GOAL`: does the goal follow in the scene? A proof tree or
the reason it does not, from Z3 on the scene grounding (golsc_rules/logic/entail.py), checked
against the closure engine. `run_goal` prints and returns the exit code."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from golsc_rules.cli.common import plural, print_diagnostics
from golsc_rules.errors import Diagnostic, GolscError, error
from golsc_rules.ir.corpus import Corpus, display_path
from golsc_rules.ir.facts import GroundLiteral, from_fol
from golsc_rules.ir.program import Program, lower
from golsc_rules.ir.scene import Scene, check_arguments, load_scene
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.logic.entail import Entailment, ProofNode, entail
from golsc_rules.syntax.source import Source

EXIT_ENTAILED, EXIT_NOT_ENTAILED, EXIT_USAGE = 0, 1, 2
GOAL_PATH = "<goal>"
MAX_ATTEMPTS = 10  # rules shown in the text explanation of a goal that does not follow


class _BadInput(Exception):
    """Diagnostics to print before exiting 2, with the sources they point into."""

    def __init__(self, diags: list[Diagnostic], sources: tuple[Source, ...] = ()) -> None:
        super().__init__("; ".join(d.message for d in diags))
        self.diags = diags
        self.sources = {s.path: s for s in sources}


def run_goal(corpus: Corpus, facts: Path, goal: str, output_format: str = "text",
             timeout: float = 10.0) -> int:
    """Print whether `goal` follows from the rules in the scene `facts`; exit code 0 entailed,
    1 not entailed or unknown, 2 bad input (the goal, the scene, the rules)."""
    if output_format not in ("text", "json"):
        return _usage([error("E110", f"unknown format {output_format!r}", None,
                             "use --format text or --format json")])
    try:
        scene = _scene(facts, corpus.vocabulary)
        lit = parse_goal(goal, corpus.vocabulary, scene)
        program = _program(corpus)
    except _BadInput as exc:
        return _usage(exc.diags, exc.sources)
    result = entail(corpus.vocabulary, program, scene, lit, timeout)
    disagreement = _cross_check(program, scene, result)
    if disagreement:
        typer.echo(f"internal error: {disagreement} (please report it)", err=True)
        return EXIT_USAGE
    if output_format == "json":
        typer.echo(json.dumps({"scene": scene.path, **result.to_json()}, indent=2))
    else:
        typer.echo(render_text(result, scene))
    return EXIT_ENTAILED if result.entailed else EXIT_NOT_ENTAILED


# ---- input --------------------------------------------------------------------------------------
def parse_goal(text: str, vocab: Vocabulary, scene: Scene) -> GroundLiteral:
    """One modal ground atom over the scene's entities: `MustYield(v1, p1)` or
    `must Yield(v1, p1)` (`must not`, `may`, `should` too). Raises _BadInput."""
    from golsc_rules.syntax.fol import parse_literals

    src = Source.of(GOAL_PATH, text)
    try:
        lits = parse_literals(src)
    except GolscError as exc:
        raise _BadInput(exc.diagnostics, (src,)) from None
    whole = src.span(0, len(text))
    if len(lits) != 1:
        raise _BadInput([error("E120", f"a goal is one modal atom, not {len(lits)} literals",
                               whole, "ask for one goal, e.g. MustYield(v1, p1)")], (src,))
    goals, diags = from_fol(lits, vocab)
    if diags:
        raise _BadInput(diags, (src,))
    lit = goals[0]
    diags = _check_goal(lit, vocab, scene)
    if diags:
        raise _BadInput(diags, (src,))
    return lit


def _check_goal(lit: GroundLiteral, vocab: Vocabulary, scene: Scene) -> list[Diagnostic]:
    if lit.modality is None:
        return [error("E140", f"goal {lit} is not a conclusion: scenes report observables, "
                      "rules conclude duties", lit.span,
                      "ask for a modal atom such as MustYield(v1, p1) or `must Yield(v1, p1)`")]
    known = ", ".join(sorted(scene.sorts)) or "none"
    return check_arguments(vocab, scene.sorts, lit, f"the scene {scene.path} declares: {known}",
                           "ask about an entity of a fitting sort")


def _scene(path: Path, vocab: Vocabulary) -> Scene:
    scene, diags = load_scene(path, vocab, display_path(path))
    if scene is None:
        raise _BadInput(diags or [error("E131", "unreadable scene", None, "check the file")])
    return scene


def _program(corpus: Corpus) -> Program:
    try:
        return lower(corpus.rules, corpus.vocabulary, corpus.priorities.pairs)
    except GolscError as exc:
        raise _BadInput(exc.diagnostics) from None


def _usage(diags: list[Diagnostic], sources: dict[str, Source] | None = None) -> int:
    print_diagnostics(diags, sources=sources)
    return EXIT_USAGE


# ---- the closure as a cross-check ---------------------------------------------------------------
def _cross_check(program: Program, scene: Scene, result: Entailment) -> str:
    """The closure engine must agree with a known Z3 verdict; returns what disagrees, or ''."""
    from golsc_rules.closure import compile_program

    if not result.verdict.known:
        return ""
    derived = result.goal in {str(a) for a in compile_program(program).closure(scene).atoms()}
    if derived == result.entailed:
        return ""
    said = "entailed" if result.entailed else "not entailed"
    return (f"Z3 says {result.goal} is {said} but the closure engine "
            f"{'derives' if derived else 'does not derive'} it")


# ---- output -------------------------------------------------------------------------------------
def render_text(result: Entailment, scene: Scene) -> str:
    """The verdict line, then the proof tree or, for each rule concluding the goal's
    predicate, what fails."""
    status = result.verdict.status.value
    if result.entailed:
        lines = [f"{result.goal}: entailed ({status}; Z3 on the grounding of {scene.path})"]
        lines += _proof_lines(result.proof, 1) if result.proof else []
        if result.proof:
            lines.append(f"rules used: {', '.join(result.proof.rules())}")
        return "\n".join(lines)
    if not result.verdict.known:
        why = f": {result.verdict.reason}" if result.verdict.reason else ""
        return f"{result.goal}: unknown ({status}{why}); not reported as entailed"
    lines = [f"{result.goal}: not entailed ({status}: the scene's perfect model makes it false)"]
    if not result.attempts:
        lines.append(f"  no rule concludes {result.goal.partition('(')[0]}")
        return "\n".join(lines)
    pred = result.goal.partition("(")[0]
    closest = sorted(result.attempts, key=lambda a: a.distance)  # stable: program order
    lines.append(f"  why not: the {plural(len(closest), 'rule')} "
                 f"concluding {pred}, closest to firing first")
    for a in closest[:MAX_ATTEMPTS]:
        binding = ", ".join(f"{v} = {e}" for v, e in a.binding)
        lines.append(f"  {a.rule_id} ({binding}): {a.reason()}")
    if len(closest) > MAX_ATTEMPTS:
        lines.append(f"  ... and {len(closest) - MAX_ATTEMPTS} more (--format json lists "
                     "every rule)")
    return "\n".join(lines)


def _proof_lines(node: ProofNode, depth: int) -> list[str]:
    pad = "  " * depth
    lines = [f"{pad}{node.atom}  by {node.rule_id}"]
    lines += [f"{pad}  fact {f}" for f in node.facts]
    for p in node.premises:
        lines += _proof_lines(p, depth + 1)
    lines += [f"{pad}  unless (none known): {e}" for e in node.absent]
    return lines
