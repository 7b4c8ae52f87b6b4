# The radsearch image: the planner, the trainer, the `radsearch` CLI and the offline tools on
# Debian 12, with the shipped model store and layouts. Build it from the repository's root:
#
#   docker build -f deploy/container/Dockerfile -t radsearch .
#
# Run the planner and the trainer on one model store, a volume, so that the planner picks up
# the versions the trainer publishes ("Containers" in the README has more):
#
#   docker volume create radsearch
#   docker run -d --name radsearch-planner -p 50051:50051 -v radsearch:/var/lib/radsearch radsearch
#   docker run -d --name radsearch-trainer -p 50052:50052 -v radsearch:/var/lib/radsearch \
#     radsearch radsearch-trainer --listen 0.0.0.0:50052 --store /var/lib/radsearch/store
#
# Both start by adding the shipped versions the store lacks (radsearch-seed-store).

FROM debian:12 AS build
# The build's packages first, in a layer of their own that a change of the sources keeps.
COPY deploy/install-deps.sh /src/deploy/install-deps.sh
RUN /src/deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
# Portable binaries (no -march=native) and no tests: deploy/test.sh runs those.
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release -DRADSEARCH_NATIVE=OFF \
      -DRADSEARCH_BUILD_TESTS=OFF \
 && cmake --build /build -j"$(nproc)" \
 && cmake --install /build --prefix /opt/radsearch

FROM debian:12
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libspdlog1.10 libfmt9 libhiredis0.14 \
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 ca-certificates \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/radsearch /usr/local
COPY deploy/container/entrypoint.sh /usr/local/bin/radsearch-entrypoint
RUN groupadd --system --gid 10001 radsearch \
 && useradd --system --uid 10001 --gid 10001 --home-dir /var/lib/radsearch radsearch \
 && mkdir -p /var/lib/radsearch && chown radsearch:radsearch /var/lib/radsearch
USER radsearch
WORKDIR /var/lib/radsearch
VOLUME /var/lib/radsearch
EXPOSE 50051 50052 9464
ENTRYPOINT ["radsearch-entrypoint"]
CMD ["radsearch-planner", "--listen", "0.0.0.0:50051", "--store", "/var/lib/radsearch/store"]
