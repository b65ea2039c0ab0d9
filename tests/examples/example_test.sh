#!/bin/sh
# example_test.sh CMAKE GENERATOR EXAMPLE_SRC WORK_DIR PREFIX RUNNER PROGRAM [CONFIGURE_ARG...]
# Configures and builds one example (examples/<name>, its own CMake project)
# against loom installed in PREFIX (by test_examples_install), then runs PROGRAM
# from its build folder, under RUNNER unless RUNNER is "-". Exits with the
# program's status: each example checks its own result.
set -eu
cmake="$1"; gen="$2"; src="$3"; work="$4"; prefix="$5"; runner="$6"; program="$7"
shift 7
rm -rf "$work"
"$cmake" -S "$src" -B "$work" -G "$gen" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  -Dloom_DIR="$prefix/lib/cmake/loom" "$@"
"$cmake" --build "$work"
if [ "$runner" = "-" ]; then
  exec "$work/$program"
fi
exec "$runner" "$work/$program"
