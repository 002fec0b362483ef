# gw_render: headless sphere renderer (OSMesa or EGL surfaceless), colour fields and maps, text,
# PNG, strips, movies (FFmpeg's libraries).  It draws frames it is given and colours them by
# what they carry: it reads no scene or trajectory file and computes no analysis (cli/scene.h,
# cli/cmd_render.c do).
# GL entry points are loaded at run time through the backend (glapi.h), and the backends
# (libOSMesa, libEGL) and FFmpeg's libraries on first use (dynload.h): none is linked, so a
# command that draws nothing does not load them.  Their headers are still needed.
pkg_check_modules(OSMESA REQUIRED osmesa)
pkg_check_modules(EGL REQUIRED egl)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
pkg_check_modules(AV REQUIRED libavformat libavcodec libswscale libavutil)
find_package(Threads REQUIRED)

add_library(gw_render STATIC
  context.c glload.c dynload.c camera.c cull.c ao.c spheres.c render.c image.c
  colormap.c field.c text.c png.c strip.c layout.c parallel.c movie.c)
target_include_directories(gw_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(gw_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIRS} ${EGL_INCLUDE_DIRS}
                           ${AV_INCLUDE_DIRS})
target_link_libraries(gw_render
  PUBLIC gw_core
  PRIVATE PkgConfig::PNG PkgConfig::ZLIB PkgConfig::FREETYPE PkgConfig::FONTCONFIG
          Threads::Threads ${CMAKE_DL_LIBS} m)
# ambient occlusion's loop over directions vectorises only when sqrt need not set errno and
# comparisons may be taken as not trapping (no flag changes a value: the sums are the same)
set_source_files_properties(ao.c PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
