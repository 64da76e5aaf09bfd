# report: figures as data (plot.h), map/servo/summary outputs (no OpenCV); render: drawing and
# PNG encoding (OpenCV core + imgproc, libpng), loaded the first time a figure is drawn;
# calibration_report: the text and figures of one calibration and one plan (calibrate --report,
# plan-calibration --png, the paper report's calibration table).
#
# The HTML pages (html_page.h) inline one of Plotly's minified bundles, pinned in
# src/vergence/report/plotly (npm ci there: scripts/setup-deps.sh) and embedded here by .incbin:
# the cartesian bundle for 2D pages, the full one for pages with a 3D view.
set(VERGENCE_PLOTLY_JS
    ${CMAKE_CURRENT_SOURCE_DIR}/plotly/node_modules/plotly.js-cartesian-dist-min/plotly-cartesian.min.js)
set(VERGENCE_PLOTLY_FULL_JS
    ${CMAKE_CURRENT_SOURCE_DIR}/plotly/node_modules/plotly.js-dist-min/plotly.min.js)
foreach(bundle ${VERGENCE_PLOTLY_JS} ${VERGENCE_PLOTLY_FULL_JS})
  if(NOT EXISTS ${bundle})
    message(FATAL_ERROR "vergence: Plotly's bundle ${bundle} is missing: run "
                        "scripts/setup-deps.sh (npm ci --prefix src/vergence/report/plotly)")
  endif()
  file(READ ${bundle} plotly_text)
  string(FIND "${plotly_text}" "</script" plotly_closes)
  if(NOT plotly_closes EQUAL -1)
    message(FATAL_ERROR "vergence: ${bundle} contains </script: it cannot be inlined")
  endif()
  unset(plotly_text)
endforeach()
enable_language(ASM)
configure_file(plotly_bundle.S.in ${CMAKE_CURRENT_BINARY_DIR}/plotly_bundle.S @ONLY)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/plotly_bundle.S PROPERTIES
                            OBJECT_DEPENDS "${VERGENCE_PLOTLY_JS};${VERGENCE_PLOTLY_FULL_JS}")
vergence_module(report SOURCES plot.cc map_output.cc accuracy_output.cc contour.cc servo_figure.cc summary_json.cc
                html_page.cc map_html.cc page_parts.cc validate_html.cc margin_html.cc plot_json.cc
                ${CMAKE_CURRENT_BINARY_DIR}/plotly_bundle.S
                DEPS vergence_sim vergence_stability vergence_io vergence_util)
vergence_module(render SOURCES plot_render.cc
                DEPS vergence_report vergence_imaging vergence_util opencv_core opencv_imgproc)
vergence_module(calibration_report SOURCES calibration_report.cc plan_html.cc calibration_html.cc
                DEPS vergence_report vergence_calibration vergence_planning vergence_util)
