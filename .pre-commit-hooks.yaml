# pre-commit hooks for repositories of traffic rules (docs/cli.md, "Editor and pre-commit").
# golsc-rules-lint checks the whole configured corpus (golsc-rules.toml or [tool.golsc-rules]:
# `corpus = [...]`), since its checks span files; pass folders with `args` to name it instead.
- id: golsc-rules-lint
  name: golsc-rules lint
  description: Check rule and vocabulary files (syntax, vocabulary, sorts, variables, citations).
  entry: golsc-rules lint
  language: python
  files: \.(rules|vocab)$
  pass_filenames: false
  require_serial: true
- id: golsc-rules-fmt
  name: golsc-rules fmt --check
  description: Fail when a rule file is not in the canonical layout (`golsc-rules fmt` fixes it).
  entry: golsc-rules fmt --check
  language: python
  files: \.rules$
