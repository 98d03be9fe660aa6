add_executable(saegt-gs main.cpp)
target_link_libraries(saegt-gs PRIVATE saegt_transport saegt_render CLI11::CLI11 saegt_warnings)
