# web — the touchscreen UI (TypeScript + Vite). Enabled with -DBISNAV_WEB=ON: `npm ci` (from the
# committed package-lock.json) and `npm run build` produce web/dist with bisnav-manifest.txt, which
# is installed to share/bisnav/web for bisnavd (config http.web_root). Needs node/npm and the
# npm registry (or a warm npm cache).
find_program(BISNAV_NPM npm REQUIRED)

set(BISNAV_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(BISNAV_WEB_STAMP ${CMAKE_CURRENT_BINARY_DIR}/npm-ci.stamp)
set(BISNAV_WEB_INDEX ${BISNAV_WEB_DIR}/dist/index.html)

add_custom_command(
  OUTPUT ${BISNAV_WEB_STAMP}
  COMMAND ${BISNAV_NPM} ci --no-audit --no-fund
  COMMAND ${CMAKE_COMMAND} -E touch ${BISNAV_WEB_STAMP}
  WORKING_DIRECTORY ${BISNAV_WEB_DIR}
  DEPENDS ${BISNAV_WEB_DIR}/package.json ${BISNAV_WEB_DIR}/package-lock.json
  COMMENT "web: npm ci"
  VERBATIM)

# Listed explicitly (no GLOB in this project's CMake): add new web/src files here.
set(BISNAV_WEB_SOURCES
  ${BISNAV_WEB_DIR}/src/app.ts
  ${BISNAV_WEB_DIR}/src/geom/hit_grid.ts
  ${BISNAV_WEB_DIR}/src/geom/planned.ts
  ${BISNAV_WEB_DIR}/src/geom/vehicle.ts
  ${BISNAV_WEB_DIR}/src/geom/view.ts
  ${BISNAV_WEB_DIR}/src/main.ts
  ${BISNAV_WEB_DIR}/src/proto/api.ts
  ${BISNAV_WEB_DIR}/src/proto/decode.ts
  ${BISNAV_WEB_DIR}/src/proto/map_grid.ts
  ${BISNAV_WEB_DIR}/src/proto/reasons.ts
  ${BISNAV_WEB_DIR}/src/proto/ws_client.ts
  ${BISNAV_WEB_DIR}/src/render/map_renderer.ts
  ${BISNAV_WEB_DIR}/src/render/plots.ts
  ${BISNAV_WEB_DIR}/src/state/store.ts
  ${BISNAV_WEB_DIR}/src/state/types.ts
  ${BISNAV_WEB_DIR}/src/styles.css
  ${BISNAV_WEB_DIR}/src/ui.ts
  ${BISNAV_WEB_DIR}/src/widgets/deadman.ts
  ${BISNAV_WEB_DIR}/src/widgets/joystick.ts
  ${BISNAV_WEB_DIR}/src/widgets/map_view.ts
)
add_custom_command(
  OUTPUT ${BISNAV_WEB_INDEX} ${BISNAV_WEB_DIR}/dist/bisnav-manifest.txt
  COMMAND ${BISNAV_NPM} run build
  WORKING_DIRECTORY ${BISNAV_WEB_DIR}
  DEPENDS ${BISNAV_WEB_STAMP} ${BISNAV_WEB_SOURCES} ${BISNAV_WEB_DIR}/index.html
          ${BISNAV_WEB_DIR}/vite.config.ts ${BISNAV_WEB_DIR}/tsconfig.json
  COMMENT "web: vite build -> web/dist"
  VERBATIM)

add_custom_target(bisnav_web ALL DEPENDS ${BISNAV_WEB_INDEX})

add_custom_target(bisnav_web_test
  COMMAND ${BISNAV_NPM} test
  WORKING_DIRECTORY ${BISNAV_WEB_DIR}
  DEPENDS ${BISNAV_WEB_STAMP}
  COMMENT "web: vitest"
  VERBATIM)

if(BUILD_TESTING)
  add_test(NAME web_unit COMMAND ${BISNAV_NPM} test WORKING_DIRECTORY ${BISNAV_WEB_DIR})
  set_tests_properties(web_unit PROPERTIES LABELS unit TIMEOUT 300)
endif()

install(DIRECTORY ${BISNAV_WEB_DIR}/dist/ DESTINATION share/bisnav/web)
