"""The linter: one small class per diagnostic code, a registry, a runner and renderers."""
