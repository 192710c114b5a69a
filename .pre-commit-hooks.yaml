# pre-commit hooks for repositories that keep CIRCA plans (https://pre-commit.com).
# In .pre-commit-config.yaml:
#   - repo: <this repository>
#     rev: v0.1.0
#     hooks:
#       - id: circa-verify          # verify the plans a commit changes
#       - id: circa-verify-lint     # parse-check changed domain files
#       - id: circa-verify-check    # re-check changed certificates
# Override `files:` in your config if your plans live elsewhere.

- id: circa-verify
  name: circa-verify (verify changed CIRCA plans)
  description: Verify each changed plan file; fails on a violation (exit 1) or bad input (exit 2).
  entry: circa-verify
  args: [verify, --quiet]
  language: python
  files: '(^|/)(plans|models)/.*\.(yaml|yml)$'
  types: [file]
  pass_filenames: true
  require_serial: true

- id: circa-verify-lint
  name: circa-verify lint (parse-check changed domain files)
  description: Parse and check changed CIRCA domain files (*.circa).
  entry: circa-verify
  args: [lint, --quiet]
  language: python
  files: '\.circa$'
  types: [file]
  pass_filenames: true

- id: circa-verify-check
  name: circa-verify check (re-check changed certificates)
  description: Re-check changed proof certificates against the files they name, without search.
  entry: circa-verify
  args: [check]
  language: python
  files: '(^|/)proofs/.*\.cert\.json$'
  types: [file]
  pass_filenames: true
