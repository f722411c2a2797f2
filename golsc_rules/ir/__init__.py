"""The typed IR: vocabulary (sorts, predicates, constraints), formulas, rules and the corpus."""
