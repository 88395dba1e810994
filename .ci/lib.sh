# Shared by .ci/checks/*.sh (sourced; not a check itself, so it lives outside checks/).

# python_with MODULE: prints the first Python (python3, then Debian's /usr/bin/python3,
# which has the python3-* packages that pyenv's may lack) that imports MODULE; fails
# when none does.
python_with() {
  local candidate
  for candidate in python3 /usr/bin/python3; do
    if "$candidate" -c "import $1" 2>/dev/null; then echo "$candidate"; return 0; fi
  done
  return 1
}
