# talus_warnings(target): -Wall -Wextra for our own code, wherever the compiler
# is g++/clang directly or behind nvcc_wrapper (which forwards host flags).
function(talus_warnings target)
  if(CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
    set(host_flags -Xcompiler=-Wall,-Wextra)
  else()
    set(host_flags -Wall -Wextra)
  endif()
  target_compile_options(${target} PRIVATE ${host_flags})
  if(TALUS_WARNINGS_AS_ERRORS AND NOT CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
