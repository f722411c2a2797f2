"""The deductive closure Cn(scene + rules): compiled semi-naive forward chaining (no z3)."""

from golsc_rules.closure.engine import Closure, Derivation, Engine, compile_program

__all__ = ["Closure", "Derivation", "Engine", "compile_program"]
