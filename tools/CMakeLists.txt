# tools/: the `visforce` CLI (one file per subcommand in tools/visforce/), scripts, toolchains.
add_subdirectory(visforce)
