#!/usr/bin/python3
"""The house's size rules (issue 24, item 6): no function over 80 lines and no type over 400 lines in
src/, include/, apps/ and python/src, counted from a definition's first line to its closing brace.

  scripts/check_function_size.py [BUILD_DIR] [-j N] [-v]

BUILD_DIR (default build/) is a configured tree with compile_commands.json (CMake writes it:
CMAKE_EXPORT_COMPILE_COMMANDS is on in CMakeLists.txt); every translation unit of those four folders
in it is read twice:
  - functions: clang-tidy's readability-function-size with LineThreshold 80 (Debian clang-tidy), whose
    count is the lines from the body's opening brace to its closing one; and the house's count (from
    the definition's first line, template line included, to the closing brace) taken from clang's AST
    through libclang. A function over 80 by either count is listed, with the larger count.
  - types: clang-tidy has no check for a class's length, so the same libclang pass (Debian
    python3-clang-14, the bindings of the installed libclang1-14) lists every class, struct or union
    definition in those folders whose extent is over 400 lines.
Each offender is printed as FILE:LINE NAME LINES (FILE relative to the repository) and the script
exits 1 when there is any, 0 when there is none, 2 when it cannot run (no compile_commands.json, no
clang-tidy, no bindings). Headers are checked through the translation units that include them; a
header no translation unit of the four folders includes is not seen.
"""

import argparse
import concurrent.futures
import json
import os
import re
import shlex
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FOLDERS = ("src", "include", "apps", os.path.join("python", "src"))
FUNCTION_LIMIT = 80
TYPE_LIMIT = 400
# Flags of GCC's command lines that clang must not see: the precompiled header CMake forces in
# (a GCC .gch clang cannot read; the header's text is what every file includes itself anyway).
DROP_WITH_VALUE = {"-o", "-MF", "-MT", "-MQ"}
DROP_ALONE = {"-c", "-MD", "-MMD", "-fpch-preprocess", "-Winvalid-pch"}


def Fail(message):
    print(f"check_function_size: {message}", file=sys.stderr)
    sys.exit(2)


def Ours(path):
    """True for a file under one of the checked folders of this repository."""
    if not path:
        return False
    relative = os.path.relpath(os.path.realpath(path), ROOT)
    return any(relative == f or relative.startswith(f + os.sep) for f in FOLDERS)


def CompileArguments(entry):
    """The entry's compiler arguments without the compiler, the output, the source and the PCH."""
    words = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
    words = words[1:]
    if words and os.path.basename(words[0]).startswith(("c++", "g++", "clang")):
        words = words[1:]  # a compiler launcher (ccache) before the compiler
    source = os.path.realpath(os.path.join(entry["directory"], entry["file"]))
    kept, skip = [], False
    for i, word in enumerate(words):
        if skip:
            skip = False
            continue
        if word in DROP_WITH_VALUE:
            skip = True
            continue
        if word in DROP_ALONE:
            continue
        if word == "-include" and i + 1 < len(words) and "cmake_pch" in words[i + 1]:
            skip = True
            continue
        if word.startswith("-include") and "cmake_pch" in word:
            continue
        if os.path.realpath(os.path.join(entry["directory"], word)) == source:
            continue
        kept.append(word)
    return kept


def TranslationUnits(build):
    """(directory, source, arguments) of every translation unit under the checked folders."""
    database = os.path.join(build, "compile_commands.json")
    if not os.path.isfile(database):
        Fail(f"{database} does not exist: configure the release build first (scripts/build.sh)")
    with open(database, encoding="utf-8") as f:
        entries = json.load(f)
    units, seen = [], set()
    for entry in entries:
        source = os.path.realpath(os.path.join(entry["directory"], entry["file"]))
        if not Ours(source) or source in seen:
            continue
        seen.add(source)
        units.append((entry["directory"], source, CompileArguments(entry)))
    if not units:
        Fail(f"{database} has no translation unit under {', '.join(FOLDERS)}")
    return units


TIDY_WARNING = re.compile(r"^(/[^:]+):(\d+):\d+: warning: function '([^']+)' exceeds recommended size")
TIDY_LINES = re.compile(r"note: (\d+) lines including whitespace and comments")


def TidyOne(tidy, unit):
    """clang-tidy's function-size findings of one translation unit: {(file, line, name): lines}."""
    directory, source, arguments = unit
    config = ("{Checks: '-*,readability-function-size', CheckOptions: "
              f"[{{key: readability-function-size.LineThreshold, value: {FUNCTION_LIMIT}}}]}}")
    header_filter = "^" + re.escape(ROOT) + "/(" + "|".join(re.escape(f) for f in FOLDERS) + ")/"
    command = [tidy, f"--config={config}", f"--header-filter={header_filter}", "--quiet", source, "--",
               *arguments, "-Wno-unknown-warning-option", "-Wno-unused-command-line-argument"]
    result = subprocess.run(command, cwd=directory, capture_output=True, text=True)
    found, current = {}, None
    for line in result.stdout.splitlines():
        match = TIDY_WARNING.match(line)
        if match:
            path, number, name = match.groups()
            current = (os.path.realpath(path), int(number), name) if Ours(path) else None
            continue
        match = TIDY_LINES.search(line)
        if match and current:
            found[current] = int(match.group(1))
            current = None
    if result.returncode != 0 and not found and "error:" in result.stdout + result.stderr:
        message = (result.stdout + result.stderr).strip().splitlines()
        Fail(f"clang-tidy could not read {os.path.relpath(source, ROOT)}: " + " | ".join(message[:3]))
    return found


def AstOne(cindex, unit):
    """The house counts of one translation unit from libclang: (functions, types), each
    {(file, line, name): lines} over the limit."""
    directory, source, arguments = unit
    index = cindex.Index.create()
    absolute = []
    for i, word in enumerate(arguments):  # libclang resolves -I paths against its own directory
        if word.startswith("-I") and len(word) > 2 and not os.path.isabs(word[2:]):
            word = "-I" + os.path.normpath(os.path.join(directory, word[2:]))
        elif i > 0 and arguments[i - 1] in ("-I", "-isystem") and not os.path.isabs(word):
            word = os.path.normpath(os.path.join(directory, word))
        absolute.append(word)
    try:
        unit_ast = index.parse(source, args=absolute + ["-Wno-everything"])
    except cindex.TranslationUnitLoadError as error:
        Fail(f"libclang could not read {os.path.relpath(source, ROOT)}: {error}")
    errors = [d for d in unit_ast.diagnostics if d.severity >= cindex.Diagnostic.Error]
    if errors:
        Fail(f"libclang could not read {os.path.relpath(source, ROOT)}: {errors[0]}")
    kinds = cindex.CursorKind
    type_kinds = {kinds.CLASS_DECL, kinds.STRUCT_DECL, kinds.UNION_DECL, kinds.CLASS_TEMPLATE,
                  kinds.CLASS_TEMPLATE_PARTIAL_SPECIALIZATION}
    function_kinds = {kinds.FUNCTION_DECL, kinds.CXX_METHOD, kinds.CONSTRUCTOR, kinds.DESTRUCTOR,
                      kinds.FUNCTION_TEMPLATE, kinds.CONVERSION_FUNCTION, kinds.LAMBDA_EXPR}
    functions, types = {}, {}
    ours = {}

    def IsOurs(cursor):
        file = cursor.location.file
        if file is None:
            return False
        name = file.name
        if name not in ours:
            ours[name] = Ours(os.path.join(directory, name))
        return ours[name]

    def Visit(cursor):
        for child in cursor.get_children():
            if not IsOurs(child):
                continue
            extent = child.extent
            lines = extent.end.line - extent.start.line + 1
            key = (os.path.realpath(os.path.join(directory, child.location.file.name)),
                   child.location.line, child.spelling or "(lambda)")
            if child.kind in type_kinds and child.is_definition() and lines > TYPE_LIMIT:
                types[key] = lines
            if child.kind in function_kinds and (child.kind == kinds.LAMBDA_EXPR or child.is_definition()) \
                    and lines > FUNCTION_LIMIT:
                functions[key] = lines
            Visit(child)

    Visit(unit_ast.cursor)
    return functions, types


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("build", nargs="?", default=os.path.join(ROOT, "build"))
    parser.add_argument("-j", "--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("-v", "--verbose", action="store_true", help="one line per translation unit")
    args = parser.parse_args()
    # clang-tidy and the libclang bindings, installed when missing (as scripts/fuzz.sh does for clang).
    subprocess.run([os.path.join(ROOT, "scripts", "deps.sh"), "clang-tidy", "python3-clang-14"], check=False)
    tidy = shutil.which("clang-tidy") or shutil.which("clang-tidy-14")
    if not tidy:
        Fail("clang-tidy is not installed (Debian clang-tidy; scripts/deps.sh clang-tidy)")
    try:
        from clang import cindex  # Debian python3-clang-14
    except ImportError:
        Fail("the libclang bindings are not installed (Debian python3-clang-14; "
             "scripts/deps.sh python3-clang-14), or this is not /usr/bin/python3")
    units = TranslationUnits(os.path.abspath(args.build))
    functions, types = {}, {}

    def Both(unit):
        return TidyOne(tidy, unit), AstOne(cindex, unit)

    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        jobs = {pool.submit(Both, unit): unit for unit in units}
        for done, job in enumerate(concurrent.futures.as_completed(jobs), 1):
            tidy_functions, (ast_functions, ast_types) = job.result()
            if args.verbose:
                print(f"check_function_size: {done}/{len(units)} {os.path.relpath(jobs[job][1], ROOT)}: "
                      f"{len(tidy_functions)} by clang-tidy, {len(ast_functions)} by the AST, "
                      f"{len(ast_types)} types", file=sys.stderr, flush=True)
            # clang-tidy counts from the opening brace, the AST from the definition's first line:
            # the same function (same file and line) keeps the larger count below.
            for found in (tidy_functions, ast_functions):
                for key, lines in found.items():
                    functions[key] = max(lines, functions.get(key, 0))
            types.update(ast_types)
    # clang-tidy names a method by its bare name, libclang too, so the same (file, line) is one
    # function; keep the larger count.
    merged = {}
    for (path, line, name), lines in functions.items():
        key = (path, line)
        if key not in merged or lines > merged[key][1]:
            merged[key] = (name, lines)
    offenders = [(p, l, n, c, "function") for (p, l), (n, c) in merged.items()]
    offenders += [(p, l, n, c, "type") for (p, l, n), c in types.items()]
    for path, line, name, lines, what in sorted(offenders):
        print(f"{os.path.relpath(path, ROOT)}:{line} {name} {lines}")
    functions_over = sum(1 for o in offenders if o[4] == "function")
    types_over = len(offenders) - functions_over
    print(f"check_function_size: {len(units)} translation units; {functions_over} functions over "
          f"{FUNCTION_LIMIT} lines, {types_over} types over {TYPE_LIMIT} lines", file=sys.stderr)
    return 1 if offenders else 0


if __name__ == "__main__":
    sys.exit(main())
