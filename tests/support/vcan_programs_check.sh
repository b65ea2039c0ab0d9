# Sourced by the two-process vcan test scripts with sim and panda set (shell:
# sh). Skips (exit 77, the reason on stdout) when the programs cannot run the
# test under scripts/vcan.
# AddressSanitizer binaries cannot run under user-mode Linux (their shadow
# memory does not fit); scripts/vcan skips those itself when they are its
# command, but here they are the script's arguments.
for b in "$sim" "$panda"; do
  if grep -qa 'libasan\.so' "$b" 2>/dev/null; then
    echo "SKIP: $b is built with AddressSanitizer, which cannot run under user-mode Linux; the release build runs this test"
    exit 77
  fi
done
# The default bus plan is CAN FD (the classic two-bus plan does not fit 1 kHz):
# loom-sim must offer FD drives.
if ! "$sim" --help 2>&1 | grep -q -- "--fd"; then
  echo "SKIP: this loom-sim has no --fd option; the controller's bus plan is CAN FD (loom-busplan)"
  exit 77
fi
