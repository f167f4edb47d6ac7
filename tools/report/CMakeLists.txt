# report: the study as a static web page (library sph_report, used by `convergence --html`, and the
# `report` executable). The front end in web/ is compiled into the library.
find_package(ZLIB REQUIRED)
pkg_check_modules(IMATH REQUIRED IMPORTED_TARGET Imath)
set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web/page.html ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.css
         ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js)
set(_assets ${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.h)
add_custom_command(OUTPUT ${_assets}
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${_assets} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${_web} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "report: embedding the page's HTML, CSS and JS")
add_library(sph_report STATIC report.cpp ${_assets})
target_include_directories(sph_report PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(sph_report PUBLIC sph_study sph_image sph_common ZLIB::ZLIB PkgConfig::IMATH
  nlohmann_json::nlohmann_json)
if(TARGET CLI11::CLI11)
  add_executable(report main.cpp)
  target_link_libraries(report PRIVATE sph_report CLI11::CLI11)
endif()
