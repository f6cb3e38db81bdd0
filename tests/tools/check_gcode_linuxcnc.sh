#!/usr/bin/env bash
# Checks a table-kinematics G-code program (as core::writeTableGcode writes it) with LinuxCNC's
# stand-alone RS274NGC interpreter, rs274 (Debian package linuxcnc-uspace).
#
#   check_gcode_linuxcnc.sh [-e LETTER] FILE
#
# Exit status: 0 the interpreter ran the whole program without error, 1 it reported an error
# (printed, with the line), 2 usage or setup problem.
#
# rs274 needs no INI file, tool table or parameter file for this. What it does need:
#  - Axes: only X Y Z A B C. Its stand-alone canon reports a fixed XYZABC machine, so U V W
#    are "Bad character" even with an INI naming them; A and C words (or B and C) are fine,
#    and C may exceed 360.
#  - No E axis ("E word with no G70, G76, M66, M67 or M68 to use it"): the extrusion words (E,
#    or the letter given with -e) are renamed to the rotary letter the program does not use
#    (B in an A-C program, A in a B-C one), so that their numbers are still parsed and G92 E0
#    stays a valid G92.
#  - No printer M-codes ("Unknown m code used: M82"): M82 and M83 are dropped.
#  - A program end ("File ended with no percent sign or program end"): M2 is appended when
#    the program has no M2 or M30.
# The rewritten program keeps the original's lines, so the line numbers reported are the
# original's. ';' and '(...)' comments are left to the interpreter, which accepts both.
set -euo pipefail

usage() {
  echo "usage: $0 [-e LETTER] FILE" >&2
  exit 2
}

extrusion=E
while getopts "e:h" option; do
  case "$option" in
  e) extrusion=$(printf '%s' "$OPTARG" | tr '[:lower:]' '[:upper:]') ;;
  *) usage ;;
  esac
done
shift $((OPTIND - 1))
[ $# -eq 1 ] || usage
input=$1
[ -r "$input" ] || {
  echo "$0: cannot read $input" >&2
  exit 2
}
case "$extrusion" in
[A-Z]) ;;
*) usage ;;
esac

rs274=${RS274:-$(command -v rs274 || true)}
[ -n "$rs274" ] || {
  echo "$0: rs274 not found (apt-get install linuxcnc-uspace)" >&2
  exit 2
}

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The program's words outside comments, upper case (a file: grep -q on a pipe would fail it
# under pipefail when grep stops reading early).
sed -e 's/;.*//' -e 's/([^)]*)//g' "$input" | tr '[:lower:]' '[:upper:]' >"$work/code.txt"
uses() { grep -Eq "$1[[:space:]]*[-+.0-9]" "$work/code.txt"; }
if uses A && uses B; then
  echo "$0: the program uses both A and B: no free letter for the $extrusion words" >&2
  exit 2
elif uses B; then
  free=A
else
  free=B
fi

# Outside comments: rename the extrusion letter, drop M82/M83.
awk -v from="$extrusion" -v to="$free" '
{
  line = $0; out = ""; n = length(line); paren = 0
  for (i = 1; i <= n; i++) {
    ch = substr(line, i, 1)
    if (paren) { out = out ch; if (ch == ")") paren = 0; continue }
    if (ch == ";") { out = out substr(line, i); break }
    if (ch == "(") { paren = 1; out = out ch; continue }
    if (toupper(ch) == "M" && match(substr(line, i), /^[Mm][ \t]*0*8[23]([^0-9.]|$)/)) {
      # Keep the character after the code (a separator or the next word).
      len = RLENGTH
      if (len > 0 && substr(line, i + len - 1, 1) ~ /[^0-9.]/) len--
      i += len - 1
      continue
    }
    if (toupper(ch) == from) ch = to
    out = out ch
  }
  print out
}' "$input" >"$work/program.ngc"

if ! grep -Eq '(^|[^A-Z])M[[:space:]]*0*(2|30)([^0-9.]|$)' "$work/code.txt"; then
  echo "M2" >>"$work/program.ngc"
fi

status=0
(cd "$work" && "$rs274" -g program.ngc canon.txt </dev/null >stdout.txt 2>stderr.txt) || status=$?
# rs274 writes "executing" to stderr on every run, then the error message and the line.
errors=$(grep -v -x -e 'executing' -e '' "$work/stderr.txt" "$work/stdout.txt" -h || true)
if [ "$status" -ne 0 ] || [ -n "$errors" ]; then
  echo "$input: rs274 reported an error (exit status $status):" >&2
  printf '%s\n' "$errors" >&2
  # rs274 prints the offending line's text; find its number in the rewritten program.
  last=$(printf '%s\n' "$errors" | tail -n 1)
  number=$(grep -n -x -F -e "$last" "$work/program.ngc" | head -n 1 | cut -d: -f1 || true)
  [ -z "$number" ] || echo "$input: line $number" >&2
  exit 1
fi
feeds=$(grep -c 'STRAIGHT_FEED' "$work/canon.txt" || true)
traverses=$(grep -c 'STRAIGHT_TRAVERSE' "$work/canon.txt" || true)
echo "$input: rs274 ok ($feeds feed moves, $traverses traverses, $extrusion as $free)"
