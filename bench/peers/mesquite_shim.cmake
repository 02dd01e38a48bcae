# Included right after Mesquite's own project() (CMAKE_PROJECT_INCLUDE): its standalone CMake
# build calls a TriBITS command that only a Trilinos build defines.
macro(TRIBITS_EXCLUDE_FILES)
endmacro()
