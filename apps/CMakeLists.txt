# Command-line tools. Thin: argument parsing and output; the work lives in engine/.
add_subdirectory(morphdemo)
add_subdirectory(morphrender)
