# The Python module radmatch (pyproject.toml, `pip install .`): the extension _radmatch over the
# library, installed with the codec module beside it (src/imaging/codecs.cpp looks next to the
# shared object that holds its code) into the package folder python/radmatch/.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

file(GLOB RADMATCH_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_radmatch ${RADMATCH_PYTHON_SOURCES})
target_link_libraries(_radmatch PRIVATE radmatch_lib radmatch_warnings radmatch_opt)

install(TARGETS _radmatch LIBRARY DESTINATION radmatch)
install(TARGETS radmatch_opencv_codecs LIBRARY DESTINATION radmatch)
