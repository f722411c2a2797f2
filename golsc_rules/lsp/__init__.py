"""The editor server (`golsc-rules lsp`): lint diagnostics as the author types, hover, go to
definition, completion and formatting over the Language Server Protocol (pygls)."""
