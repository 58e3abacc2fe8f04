FROM gcr.io/oss-fuzz-base/base-builder-rust
RUN git clone --depth 1 https://example.invalid/cavoid.git $SRC/cavoid
WORKDIR $SRC/cavoid
COPY build.sh $SRC/
