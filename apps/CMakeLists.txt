# Command-line tools and the viewer. Thin: argument parsing, output, UI; the work lives in engine/.
add_subdirectory(morphdemo)
add_subdirectory(morphrender)
add_subdirectory(morphview)
