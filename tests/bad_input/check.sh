#!/bin/sh
# Bad-input check: check.sh MPSFSI SCENE.ini [--good]
#
# SCENE.ini's first line is '; expect: FRAGMENT'; an optional second line
# '; args: ...' gives extra command-line arguments (e.g. --set overrides).
# Both `MPSFSI run SCENE --out TMP/out ARGS` and `MPSFSI check SCENE ARGS` must:
#   - exit with status exactly 2 (bad input),
#   - print FRAGMENT on stderr,
#   - print nothing that says the program crashed (signal, sanitizer report),
#   - leave no half-written file (*.tmp.*) in the output folder.
# With --good the scene must instead pass `check` with status 0 (a positive
# control: the corpus files are one-change mutations of such scenes).
set -u
MPSFSI=$1
INI=$2
MODE=${3:-}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mpsfsi_bad.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' INT TERM
fail=0

say() { printf '%s\n' "$*"; }

# No test may hang: a scene that accidentally runs is cut off (status 124 then fails).
if command -v timeout >/dev/null 2>&1; then LIMIT="timeout 120"; else LIMIT=""; fi

if [ "$MODE" = "--good" ]; then
    $LIMIT "$MPSFSI" check "$INI" >"$tmp/stdout" 2>"$tmp/stderr"
    st=$?
    if [ "$st" -ne 0 ]; then
        say "FAIL: $INI: 'check' exited $st, expected 0 (control scene must be valid)"
        cat "$tmp/stderr"
        exit 1
    fi
    say "ok: $INI is valid"
    exit 0
fi

expect=$(sed -n '1s/^; expect: //p' "$INI")
if [ -z "$expect" ]; then
    say "FAIL: $INI: the first line must be '; expect: FRAGMENT'"
    exit 1
fi
args=$(sed -n '2s/^; args: //p' "$INI")

check_output() { # $1 = command name, $2 = exit status
    if [ "$2" -ne 2 ]; then
        say "FAIL: '$1' exited $2, expected 2 (bad input)"
        fail=1
    fi
    if ! grep -F -q -- "$expect" "$tmp/stderr"; then
        say "FAIL: '$1': stderr lacks: $expect"
        fail=1
    fi
    if grep -E -q 'Segmentation|AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|runtime error:|Aborted|core dumped|internal error' "$tmp/stderr"; then
        say "FAIL: '$1': crash, sanitizer or internal-error text on stderr"
        fail=1
    fi
    if [ "$fail" -ne 0 ]; then
        say "--- stderr of '$1':"
        cat "$tmp/stderr"
    fi
}

set -f # args are split on blanks, never globbed
# shellcheck disable=SC2086
$LIMIT "$MPSFSI" run "$INI" --out "$tmp/out" $args >"$tmp/stdout" 2>"$tmp/stderr"
check_output run $?
if [ -d "$tmp/out" ]; then
    half=$(find "$tmp/out" -name '*.tmp*' -print)
    if [ -n "$half" ]; then
        say "FAIL: half-written files remain: $half"
        fail=1
    fi
fi
# shellcheck disable=SC2086
$LIMIT "$MPSFSI" check "$INI" $args >"$tmp/stdout" 2>"$tmp/stderr"
check_output check $?
set +f

if [ "$fail" -eq 0 ]; then
    say "ok: $INI -> exit 2, '$expect'"
fi
exit "$fail"
