"""Front ends: Lark grammars that turn rule, vocabulary and scene text into ASTs with spans."""
