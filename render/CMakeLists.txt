# gw_render: headless sphere renderer (OSMesa or EGL surfaceless), colour fields and maps, text,
# PNG, strips, movies (FFmpeg's libraries).  It draws frames it is given and colours them by
# what they carry: it reads no scene or trajectory file and computes no analysis (cli/scene.h,
# cli/cmd_render.c do).
# GL entry points are loaded at run time through the backend (glapi.h), so neither libGL
# nor libOpenGL is linked: only libOSMesa and libEGL, which both hand them out.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
pkg_check_modules(AV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
find_package(Threads REQUIRED)

add_library(gw_render STATIC
  context.c glload.c camera.c cull.c ao.c spheres.c render.c image.c
  colormap.c field.c text.c png.c strip.c layout.c parallel.c movie.c)
target_include_directories(gw_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_render
  PUBLIC gw_core
  PRIVATE PkgConfig::OSMESA PkgConfig::EGL PkgConfig::PNG PkgConfig::ZLIB PkgConfig::FREETYPE
          PkgConfig::FONTCONFIG PkgConfig::AV Threads::Threads m)
# ambient occlusion's loop over directions vectorises only when sqrt need not set errno and
# comparisons may be taken as not trapping (no flag changes a value: the sums are the same)
set_source_files_properties(ao.c PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
