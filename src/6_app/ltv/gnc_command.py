"""Whether a ``--gnc-cmd`` command line can start, judged before anything flies.

The orchestrator runs the line with ``/bin/sh`` in this process's folder; a program that is not
there would only show as a node that died at once, after the run folder was made.  Here each
simple command of the line is looked at as the shell would find it: its program on ``PATH`` (or
the path it names), and for ``python SCRIPT`` the script.  What cannot be judged without running
the shell (a word with ``$``, a program after a ``cd``) is left to the run.
"""
from __future__ import annotations

import os
import re
import shlex
import shutil
from pathlib import Path

OPERATORS = {";", "&", "&&", "|", "||", "(", ")", ";;", "|&"}
BUILTINS = {".", ":", "[", "alias", "break", "case", "cd", "continue", "do", "done", "echo", "elif", "else", "esac",
            "eval", "exit", "export", "false", "fi", "for", "if", "printf", "pwd", "read", "readonly", "return",
            "set", "shift", "source", "test", "then", "trap", "true", "type", "ulimit", "umask", "unset", "until",
            "wait", "while", "{", "}", "!"}
WRAPPERS = {"exec", "command", "nohup", "env", "nice", "time", "setsid"}
"""Words that run the next one: the program is the word after them (and their options)."""
PYTHON = re.compile(r"python[0-9.]*$")
SHELLS = {"sh", "bash", "dash", "zsh", "ksh"}


def _simple_commands(tokens: list[str]):
    """The shell line's simple commands, split at its control operators."""
    cmd: list[str] = []
    for tok in tokens:
        if tok in OPERATORS:
            if cmd:
                yield cmd
            cmd = []
        else:
            cmd.append(tok)
    if cmd:
        yield cmd


def _program(words: list[str]) -> tuple[str | None, list[str]]:
    """The program word of a simple command and its arguments (assignments, redirections and
    wrappers such as ``exec`` or ``env`` skipped).
    """
    i = 0
    while i < len(words):
        w = words[i]
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*=.*", w):  # VAR=value before the program
            i += 1
        elif re.fullmatch(r"[0-9]*[<>]+&?", w):  # a redirection and its target
            i += 2
        elif w in WRAPPERS:
            i += 1
            while i < len(words) and (words[i].startswith("-") or (w == "env" and "=" in words[i])):
                i += 2 if w == "nice" and words[i] == "-n" else 1
        else:
            return w, words[i + 1:]
    return None, []


def gnc_command_problem(line: str, cwd: str | Path | None = None) -> str | None:
    """Why the shell line ``line`` cannot start its GNC, or None when it can (as far as can be seen)."""
    if not line or not line.strip():
        return "an empty command"
    try:
        lexer = shlex.shlex(line, posix=True, punctuation_chars=";&|()<>")
        lexer.whitespace_split = True
        tokens = list(lexer)
    except ValueError as exc:
        return f"not a shell command line: {exc}"
    syntax = _shell_syntax_error(line)
    if syntax:
        return f"not valid /bin/sh syntax: {syntax}"
    where = Path(cwd or os.getcwd())
    named = False  # a program word found in some simple command
    for words in _simple_commands(tokens):
        prog, args = _program(words)
        named = named or prog is not None
        if prog is None or any(c in prog for c in "$`*?[~"):
            continue  # expanded by the shell: judged when it runs
        if prog in BUILTINS:
            if prog == "cd":
                return None  # what follows runs elsewhere
            continue
        if "/" in prog:
            path = where / prog
            if path.is_dir():
                return f"{prog}: a folder, not a program"
            if not path.is_file():
                return f"{prog}: no such file"
            if not os.access(path, os.X_OK):
                return f"{prog}: not executable (chmod +x, or run it with its interpreter)"
        elif shutil.which(prog) is None:
            return f"{prog}: command not found (not a program on PATH)"
        name = Path(prog).name
        script = _python_script(args) if PYTHON.match(name) else _shell_script(args) if name in SHELLS else None
        if script is not None and not any(c in script for c in "$`*?[~"):
            if (where / script).is_dir():
                return f"{script}: a folder, not a script (the script {name} would run)"
            if not (where / script).is_file():
                return f"{script}: no such file (the script {name} would run)"
    if not named:
        return "names no program to run (only assignments, redirections or wrappers such as exec)"
    return None


def _shell_syntax_error(line: str) -> str | None:
    """The first line of ``/bin/sh -n``'s complaint about ``line`` (read, not run), or None."""
    import subprocess

    try:
        p = subprocess.run(["/bin/sh", "-n", "-c", line], capture_output=True, text=True, timeout=10,
                           stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired):
        return None  # no shell to ask: the run will tell
    if p.returncode == 0:
        return None
    return (p.stderr.strip().splitlines() or [f"exit {p.returncode}"])[-1][:200]


def _shell_script(args: list[str]) -> str | None:
    """The script of ``sh [options] SCRIPT ...``; None for ``-c`` or none given."""
    for a in args:
        if a == "-c" or (a.startswith("-") and "c" in a[1:] and not a.startswith("--")):
            return None
        if not a.startswith("-") and not a.startswith("+"):
            return a
    return None


def _python_script(args: list[str]) -> str | None:
    """The script of ``python [options] SCRIPT ...``; None for ``-m``/``-c`` or none given."""
    i = 0
    while i < len(args):
        a = args[i]
        if a in ("-m", "-c") or a.startswith(("-m", "-c")) and len(a) > 2 and a[1] in "mc":
            return None
        if a in ("-W", "-X"):  # options that take a value
            i += 2
            continue
        if not a.startswith("-") or a == "-":
            return None if a == "-" else a
        i += 1
    return None
