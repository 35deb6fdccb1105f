# The parameter estimator's structure database (docs/estimator.md): sampler, descriptors (device
# passes and their C++ reference), database files, builder, FLANN index, query and evaluation.
# -ffp-contract=off as in the engine: the reference code must not fuse a*b+c.
find_package(ZLIB REQUIRED)  # CRC-32 of the database files
file(GLOB SPT_ESTIMATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(spt_estimator STATIC ${SPT_ESTIMATOR_SOURCES})
target_compile_options(spt_estimator PRIVATE -ffp-contract=off)
target_include_directories(spt_estimator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spt_estimator PUBLIC spt_structure spt_pptbf spt_vk spt_io spt_flann ZLIB::ZLIB)
# The prebuilt default database (estimator/default_db.h) is looked up in this source tree.
target_compile_definitions(spt_estimator PRIVATE SPT_DEFAULT_DB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
