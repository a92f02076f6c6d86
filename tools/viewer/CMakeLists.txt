# The avatar viewer page (README.md): three.js and esbuild from npm at the versions pinned in
# package-lock.json (`npm ci` into the build tree), bundled into dist/ for `mocapi bridge`
# and the tests. Skipped, with a message, where node or npm is absent.
find_program(MOCAPI_NODE node)
find_program(MOCAPI_NPM npm)
if(NOT MOCAPI_NODE OR NOT MOCAPI_NPM OR CMAKE_CROSSCOMPILING)
  message(STATUS "viewer: node/npm not found (or cross build): the viewer page and its tests are not built")
  return()
endif()
set(_npm ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(_stamp ${_npm}/node_modules/.package-lock.json)
add_custom_command(OUTPUT ${_stamp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_npm}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${_npm}/
  COMMAND ${MOCAPI_NPM} ci --prefix ${_npm} --no-audit --no-fund --loglevel=error
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "viewer: npm ci (three, esbuild, puppeteer-core at the locked versions)"
  VERBATIM)
file(GLOB _viewer_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/dist/viewer.js ${CMAKE_CURRENT_BINARY_DIR}/dist/index.html
  COMMAND ${CMAKE_COMMAND} -E env MOCAPI_NODE_MODULES=${_npm}/node_modules
    ${MOCAPI_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${CMAKE_CURRENT_BINARY_DIR}/dist
  DEPENDS ${_stamp} ${_viewer_src} ${CMAKE_CURRENT_SOURCE_DIR}/index.html ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
  COMMENT "viewer: bundling dist/viewer.js"
  VERBATIM)
add_custom_target(mocapi_viewer ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/dist/viewer.js)
set(MOCAPI_VIEWER_NODE_MODULES ${_npm}/node_modules CACHE INTERNAL "")
# The page beside the installed program: `mocapi bridge` finds it in ../share/mocapi/viewer.
install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/dist/ DESTINATION share/mocapi/viewer)
