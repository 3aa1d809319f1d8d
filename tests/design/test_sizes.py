#!/usr/bin/env python3
"""Sizes a reader can hold: no source file in src/ above 700 lines, no function above 120 lines
(declarative tables, an initialiser after "=", are not functions), and no `#if DEMBOND_AVX512`
inside a function body: the vector kernels live in files or file-scope blocks of their own, and
the scalar path reads without them.

Functions are found by brace depth on the source with comments, strings and character literals
blanked: a brace opened at namespace or class scope whose head (the text since the last ';',
'{' or '}') is not a namespace, class, struct, union, enum or an initialiser opens a function
body, which ends at its matching brace. Lambdas and blocks inside it count towards it."""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
MAX_FILE_LINES, MAX_FUNCTION_LINES = 700, 120
SCOPE_HEAD = re.compile(r'\b(namespace|class|struct|union|enum)\b|extern\s+"C"')
LITERALS = re.compile(r'//[^\n]*|/\*.*?\*/|R"(?P<d>[^(\s]*)\(.*?\)(?P=d)"|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'',
                      re.S)


def blank(text: str) -> str:
    """Comments and literals replaced by spaces, newlines kept (so line numbers stay)."""
    def keep_lines(m):
        s = m.group(0)
        if s.startswith(("//", "/*")):
            return "".join("\n" if ch == "\n" else " " for ch in s)
        return s[0] + "".join("\n" if ch == "\n" else " " for ch in s[1:-1]) + s[-1]
    return LITERALS.sub(keep_lines, text)


def functions(text: str):
    """(first line, last line) of every function body at namespace or class scope."""
    code = blank(text)
    stack, head_start, line = [], 0, 1
    for i, ch in enumerate(code):
        if ch == "\n":
            line += 1
        elif ch == "{":
            head = code[head_start:i]
            inside_function = any(kind == "fn" for kind, _ in stack)
            if inside_function:
                kind = "block"
            elif SCOPE_HEAD.search(head.split("(")[0]) or re.search(r"=\s*$", head):
                kind = "scope"
            elif head.rstrip().endswith((")", "const", "noexcept", "override", "final")) or "->" in head:
                kind = "fn"
            else:
                kind = "scope"
            stack.append((kind, line))
            head_start = i + 1
        elif ch == "}":
            if stack:
                kind, first = stack.pop()
                if kind == "fn":
                    yield first, line
            head_start = i + 1
        elif ch == ";":
            head_start = i + 1


def main() -> int:
    problems = []
    for source in sorted((ROOT / "src").rglob("*.[ch]pp")):
        rel = source.relative_to(ROOT)
        text = source.read_text()
        lines = text.count("\n")
        if lines > MAX_FILE_LINES:
            problems.append(f"{rel}: {lines} lines (at most {MAX_FILE_LINES})")
        bodies = list(functions(text))
        for first, last in bodies:
            if last - first + 1 > MAX_FUNCTION_LINES:
                problems.append(f"{rel}:{first}: a function of {last - first + 1} lines (at most {MAX_FUNCTION_LINES})")
        for n, src_line in enumerate(text.splitlines(), 1):
            if re.match(r"\s*#\s*(if|ifdef|elif)\b.*DEMBOND_AVX512", src_line) and \
                    any(first < n < last for first, last in bodies):
                problems.append(f"{rel}:{n}: #if DEMBOND_AVX512 inside a function body")
    for p in problems:
        print(p)
    print(f"{len(problems)} size problem(s)" if problems else
          f"every file of src/ within {MAX_FILE_LINES} lines, every function within {MAX_FUNCTION_LINES}, "
          "no #if DEMBOND_AVX512 in a function")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
