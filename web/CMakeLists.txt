# The page as the service serves it: web/'s own files and the npm packages it loads, copied at
# build time into <build>/share/rockdem/web — the same place relative to the executable as in
# an install (<prefix>/bin/rockdem, <prefix>/share/rockdem/web), so `rockdem serve` finds it
# from its own path and nothing at run time needs the source tree or web/node_modules.
set(ROCKDEM_WEB_OUT ${CMAKE_BINARY_DIR}/share/rockdem/web PARENT_SCOPE)
set(out ${CMAKE_BINARY_DIR}/share/rockdem/web)

# Not recursive: web/node_modules must not be copied wholesale.
file(GLOB page_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*.html ${CMAKE_CURRENT_SOURCE_DIR}/*.css ${CMAKE_CURRENT_SOURCE_DIR}/js/*.js)
# The vendored packages: npm package, files the page loads (at /vendor/<package>/<file name>).
set(vendor_files
  "uplot dist/uPlot.esm.js"
  "uplot dist/uPlot.min.css"
  "uplot LICENSE"
  "three build/three.module.js"
  "three build/three.core.js"
  "three LICENSE")

set(outputs)
foreach(f ${page_files})
  add_custom_command(OUTPUT ${out}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${out}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND outputs ${out}/${f})
endforeach()
set(missing)
foreach(entry ${vendor_files})
  separate_arguments(parts UNIX_COMMAND "${entry}")
  list(GET parts 0 package)
  list(GET parts 1 file)
  get_filename_component(name ${file} NAME)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/${package}/${file})
  if(EXISTS ${src})
    add_custom_command(OUTPUT ${out}/vendor/${package}/${name}
      COMMAND ${CMAKE_COMMAND} -E copy ${src} ${out}/vendor/${package}/${name}
      DEPENDS ${src} VERBATIM)
    list(APPEND outputs ${out}/vendor/${package}/${name})
  else()
    list(APPEND missing ${package}/${file})
  endif()
endforeach()
if(missing)
  # A build without `npm ci` still serves the page; it shows that the plots could not load.
  message(WARNING "web/node_modules lacks ${missing}: the page will run without its plots "
                  "(run deploy/setup.sh or `npm ci` in web/, then cmake again)")
endif()
add_custom_target(rockdem_web ALL DEPENDS ${outputs})
