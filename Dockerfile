# The same steps as scripts/run.sh, in a Debian 12 image: build, test, serve on port 8080.
FROM debian:bookworm-slim
RUN apt-get update && apt-get install -y --no-install-recommends \
      cmake g++ make pkg-config libeigen3-dev libboost-dev nlohmann-json3-dev \
      libcpp-httplib-dev libgtest-dev libgmock-dev libbenchmark-dev libpng-dev curl python3 \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN scripts/build.sh -DFUNNELRAS_BUILD_BENCH=OFF && ctest --test-dir build --output-on-failure
EXPOSE 8080
CMD ["build/server/funnelras", "serve", "--host", "0.0.0.0", "--port", "8080", \
     "--examples", "examples", "--web", "web"]
