# Run at every build (the dembond_commit target in CMakeLists.txt): writes OUT, a header that
# defines DEMBOND_COMMIT as the checkout's commit, with "+dirty" when tracked files differ from
# it, or "unknown" outside a git checkout. The file is rewritten only when that text changes,
# so that only main.cpp recompiles, and only after a commit or an edit.
execute_process(COMMAND git -C "${SOURCE}" rev-parse --short=12 HEAD OUTPUT_VARIABLE commit
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
if(failed OR NOT commit)
  set(commit unknown)
else()
  execute_process(COMMAND git -C "${SOURCE}" diff --quiet HEAD -- RESULT_VARIABLE dirty ERROR_QUIET)
  if(dirty)
    string(APPEND commit "+dirty")
  endif()
endif()
set(text "#define DEMBOND_COMMIT \"${commit}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
