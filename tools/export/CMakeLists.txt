# rlshape-export: the command line over the shared run loader and weight writers (tools/common).
add_executable(rlshape-export main.cc)
target_link_libraries(rlshape-export PRIVATE rls_tools_common rls_models rls_env rls_host)
target_include_directories(rlshape-export PRIVATE ${PROJECT_SOURCE_DIR})
rls_target_defaults(rlshape-export)
