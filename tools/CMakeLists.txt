# tools/: the `visforce` CLI (one file per subcommand in tools/visforce/), scripts, toolchains.
add_subdirectory(visforce)
add_subdirectory(imageio)
add_subdirectory(contour_fit)
add_subdirectory(calib)
