# ibatm_explorer: `ibatm explore`, the HTTP server and the page it serves.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3.10 REQUIRED)

# The page is plain HTML, CSS and JavaScript in page/, embedded into the binary as one
# string (no CDN, no files to find at run time: the explorer works offline).
set(IBATM_PAGE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/page)
set(IBATM_PAGE_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/experiments/explorer/explorer_page.h)
add_custom_command(OUTPUT ${IBATM_PAGE_HEADER}
  COMMAND ${CMAKE_COMMAND} -DPAGE_DIR=${IBATM_PAGE_DIR} -DOUT=${IBATM_PAGE_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  DEPENDS ${IBATM_PAGE_DIR}/explorer.html ${IBATM_PAGE_DIR}/explorer.css ${IBATM_PAGE_DIR}/explorer.js
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  COMMENT "Embedding the explorer page")

add_library(ibatm_explorer STATIC explore_command.cpp explorer_session.cpp explorer_server.cpp frame_bytes.cpp hangup_watch.cpp
  save_folder.cpp
  ${IBATM_PAGE_HEADER})
target_include_directories(ibatm_explorer PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(ibatm_explorer PUBLIC ibatm_experiments nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CPPHTTPLIB ibatm_warnings)
