#!/bin/sh
# SocketCAN under a memory checker: runs inside scripts/vcan (a real kernel CAN
# stack, user-mode Linux here). Valgrind's memcheck runs the whole SocketCAN test
# program (socket set-up, send, recvmmsg with control messages, error frames,
# filters, overflow counting) and must find no error; then the planted fixture
# (an uninitialised control byte after recvmmsg) must be reported, or the check
# proves nothing. ASan cannot run under user-mode Linux; memcheck can.
# usage: memcheck_vcan.sh TEST_PROGRAM FIXTURE_PROGRAM
set -u
command -v valgrind >/dev/null || { echo "SKIP: valgrind is not installed (apt-get install valgrind)"; exit 77; }
memcheck="valgrind --tool=memcheck --error-exitcode=99 --leak-check=full -q"  # (add --track-origins=yes to trace an uninitialised value)
echo "== memcheck: $1"
$memcheck "$1"
rc=$?
[ $rc -eq 77 ] && { echo "SKIP: $1 found no vcan0"; exit 77; }
[ $rc -eq 0 ] || { echo "FAIL: $1 under memcheck exited $rc (99: memcheck found errors, above)"; exit 1; }
echo "== memcheck: $2 (planted: an uninitialised control byte after recvmmsg)"
$memcheck "$2"
rc=$?
[ $rc -eq 99 ] || { echo "FAIL: memcheck did not report the planted read (exit $rc, expected 99)"; exit 1; }
echo "OK: no memcheck error in $1; the planted one was reported"
