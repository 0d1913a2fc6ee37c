# The same steps as scripts/run.sh, in a Debian 12 image: build, test, serve on port 8080.
FROM debian:bookworm-slim
RUN apt-get update && apt-get install -y --no-install-recommends \
      cmake g++ make pkg-config libeigen3-dev libboost-dev nlohmann-json3-dev \
      libcpp-httplib-dev libcli11-dev libssl-dev libgtest-dev libgmock-dev libbenchmark-dev libpng-dev \
      libfreetype-dev fonts-dejavu-core \
      libosmesa6-dev libegl-dev libegl1-mesa-dev libgl-dev libegl-mesa0 libgl1-mesa-dri \
      curl python3 python3-jsonschema nodejs npm \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# The page's libraries from web/package-lock.json (the browser tests are not run in the image).
RUN cd web && npm ci --omit=dev --no-audit --no-fund
RUN scripts/build.sh -DFUNNELRAS_BUILD_BENCH=OFF -DFUNNELRAS_BUILD_BROWSER_TESTS=OFF && ctest --test-dir build --output-on-failure
EXPOSE 8080
CMD ["build/server/funnelras", "serve", "--host", "0.0.0.0", "--port", "8080", \
     "--examples", "examples", "--web", "web"]
