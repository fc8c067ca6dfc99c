# shoal's binaries on the runtime layer. Built on the host (tools/build) and
# installed with `cmake --install` into the build context: nothing compiles
# here, so a code change costs one COPY layer.
ARG DEPS
FROM ${DEPS}
COPY stage/ /usr/local/
RUN ldconfig && shoal-world --help > /dev/null && shoal-robot --help > /dev/null
LABEL shoal.part=binaries
WORKDIR /out
