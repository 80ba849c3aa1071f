# The browser viewer (`perimeter view`): the page's own files plus the ES
# modules of three.js and uPlot (npm, viewer/node_modules, installed by
# `npm ci` in scripts/setup.sh) copied into ${PROJECT_BINARY_DIR}/viewer,
# with an import map in index.html: a static page that needs no network.
set(VIEWER_OUT ${PROJECT_BINARY_DIR}/viewer)
set(NM ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
# source (relative to viewer/) -> destination (relative to VIEWER_OUT)
set(VIEWER_FILES
  "index.html=index.html"
  "src/main.js=src/main.js"
  "src/state.js=src/state.js"
  "src/charts.js=src/charts.js"
  "src/style.css=src/style.css")
set(VIEWER_VENDOR
  "three/build/three.module.js=vendor/three/three.module.js"
  "three/build/three.core.js=vendor/three/three.core.js"
  "three/examples/jsm/controls/OrbitControls.js=vendor/three/addons/controls/OrbitControls.js"
  "three/LICENSE=vendor/three/LICENSE"
  "uplot/dist/uPlot.esm.js=vendor/uplot/uPlot.esm.js"
  "uplot/dist/uPlot.min.css=vendor/uplot/uPlot.min.css"
  "uplot/LICENSE=vendor/uplot/LICENSE")

if(NOT EXISTS ${NM}/three/build/three.module.js OR NOT EXISTS ${NM}/uplot/dist/uPlot.esm.js)
  message(WARNING "viewer: ${NM} lacks three/uplot: run `npm ci` in viewer/ (scripts/setup.sh does) "
                  "and configure again; `perimeter view` needs the page")
  set(VIEWER_VENDOR "")
endif()

set(outputs "")
foreach(pair IN LISTS VIEWER_FILES VIEWER_VENDOR)
  string(REPLACE "=" ";" pair "${pair}")
  list(GET pair 0 src)
  list(GET pair 1 dst)
  if(src MATCHES "^(three|uplot)/")
    set(src ${NM}/${src})
  else()
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/${src})
  endif()
  add_custom_command(OUTPUT ${VIEWER_OUT}/${dst}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${VIEWER_OUT}/${dst}
                     DEPENDS ${src} VERBATIM)
  list(APPEND outputs ${VIEWER_OUT}/${dst})
endforeach()
add_custom_target(perimeter_viewer ALL DEPENDS ${outputs})
install(DIRECTORY ${VIEWER_OUT}/ DESTINATION share/perimeter/viewer)
