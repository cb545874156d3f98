# Storage: checkpoints, content-addressed objects, event logs, run store (and HDF5 profiles).
# Every .cpp and .capnp here is picked up by glob, so adding a file needs no CMake edit.
file(GLOB STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB STORAGE_SCHEMAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.capnp)

# Generated headers land in <build>/generated/storage/<name>.capnp.h, so code includes them
# as "storage/<name>.capnp.h" just like the hand-written headers.
set(CAPNPC_SRC_PREFIX ${PROJECT_SOURCE_DIR})
set(CAPNPC_OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${CAPNPC_OUTPUT_DIR}/storage)
capnp_generate_cpp(STORAGE_CAPNP_SOURCES STORAGE_CAPNP_HEADERS ${STORAGE_SCHEMAS})

add_library(chute_storage STATIC ${STORAGE_SOURCES} ${STORAGE_CAPNP_SOURCES})
chute_layer_headers(chute_storage storage)
target_include_directories(chute_storage PUBLIC ${HDF5_INCLUDE_DIRS} ${CAPNPC_OUTPUT_DIR})
# experiments/ for the observables' value types that profile files hold, and the LAMMPS
# model the input script spells out.
target_link_libraries(chute_storage PUBLIC chute_core chute_experiments ${HDF5_C_HL_LIBRARIES} ${HDF5_C_LIBRARIES} CapnProto::capnp
                      zstd::libzstd_shared OpenSSL::Crypto)
