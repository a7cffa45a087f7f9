# One Ed25519 verification of a 4 KiB message: instructions under -icount shift=6, and
# that the verifier runs right on this board (docs/timing.md, "Ed25519 verification").
# Integer code only: the same image on both boards, no soft float or double.
pvg_add_firmware(pvg_crypto SOURCES main.cpp ../timing/tick_counter.cpp LIBS pvg::core)
target_include_directories(pvg_crypto PRIVATE ../common ../timing)

# Budgets about 3.5 % above the counts measured when they were set (docs/timing.md);
# deterministic under -icount, so exceeding one is a regression, not noise.
if(PVG_BOARD STREQUAL "mps2-an386")
  set(_verify_budget 1690000)  # measured 1 631 888
  set(_sha_budget 344000)      # measured 332 464
else()
  set(_verify_budget 1740000)  # measured 1 678 135
  set(_sha_budget 352000)      # measured 339 858
endif()
pvg_add_qemu_test(crypto.verify_4k IMAGE pvg_crypto ICOUNT 6 ARGS "verify_4k 3 ${_verify_budget}" TIMEOUT 120
  LABELS timing)
pvg_add_qemu_test(crypto.sha512_4k IMAGE pvg_crypto ICOUNT 6 ARGS "sha512_4k 3 ${_sha_budget}" TIMEOUT 60 LABELS timing)
pvg_add_qemu_test(crypto.parts IMAGE pvg_crypto ICOUNT 6 ARGS "parts" TIMEOUT 60 LABELS timing)
# Authenticated commands (app/command_auth.hpp): the checks' instructions (docs/timing.md).
pvg_add_qemu_test(crypto.secoc IMAGE pvg_crypto ICOUNT 6 ARGS "secoc" TIMEOUT 60 LABELS timing)
