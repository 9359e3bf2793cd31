add_library(fx_tool INTERFACE)
