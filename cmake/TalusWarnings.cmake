# talus_warnings(target): -Wall -Wextra for our own code. nvcc_wrapper and
# hipcc forward these to the host compiler themselves.
function(talus_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(TALUS_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
