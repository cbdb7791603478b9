# Cyclone DDS C types from the same IDL. Its own directory, because idlc writes nadine.h/nadine.c
# into CMAKE_CURRENT_BINARY_DIR and fastddsgen's nadine.h must not be found by the same TU (P6).
idlc_generate(TARGET nadine_dds_cyclone_types FILES ${NADINE_IDL} WARNINGS no-implicit-extensibility)
