add_library(fx_common INTERFACE)
if(FX_BAD)
  target_link_libraries(fx_common INTERFACE fx_tool)
endif()
