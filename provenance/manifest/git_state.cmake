# Run by every build (cmake -P): writes OUTPUT, a header with the git commit and dirty
# flag of SOURCE_DIR, touching it only when they change so an unchanged tree rebuilds
# nothing. Outside a git checkout of SOURCE_DIR itself (a release tarball, or a tarball
# unpacked inside some other repository) the commit is "unknown".
#   -DGIT=<git executable or empty> -DSOURCE_DIR=<project root> -DOUTPUT=<header>

set(commit "unknown")
set(dirty 1)

if(GIT)
  execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" rev-parse --show-toplevel
                  OUTPUT_VARIABLE top RESULT_VARIABLE rc
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0)
    file(REAL_PATH "${top}" top_real)
    file(REAL_PATH "${SOURCE_DIR}" source_real)
  endif()
  if(rc EQUAL 0 AND top_real STREQUAL source_real)
    execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" rev-parse --verify HEAD
                    OUTPUT_VARIABLE head RESULT_VARIABLE rc_head
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    # --no-optional-locks: a build must not take the index lock from a concurrent git.
    # Untracked files count: sources are globbed, so a new file changes the binary.
    execute_process(COMMAND "${GIT}" --no-optional-locks -C "${SOURCE_DIR}" status
                            --porcelain --untracked-files=normal
                    OUTPUT_VARIABLE status RESULT_VARIABLE rc_status ERROR_QUIET)
    if(rc_head EQUAL 0 AND rc_status EQUAL 0)
      set(commit "${head}")
      if(status STREQUAL "")
        set(dirty 0)
      endif()
    endif()
  endif()
endif()

set(content "// Generated at build time by provenance/git_state.cmake.
#pragma once
#define CHUTE_GIT_COMMIT \"${commit}\"
#define CHUTE_GIT_DIRTY ${dirty}
")

set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUTPUT}" "${content}")
endif()
