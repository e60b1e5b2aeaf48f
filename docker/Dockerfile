# One image for every Gust process (docs/deployment.md). Build from the repository root:
#   docker build -f docker/Dockerfile -t gust:latest .
# or `docker-compose -f docker/compose.yaml build`.
#
# Stage 1 (build): Debian 12 with the -dev packages of scripts/setup, a Release build,
# `cmake --install` of the gust_* apps, and the list of runtime packages their shared
# libraries come from (docker/runtime-packages.sh, derived with ldd + dpkg so it cannot
# drift from what the binaries load).
# Stage 2 (runtime): Debian 12 slim with only those runtime libraries, the binaries in
# /opt/gust/bin, the configuration in /opt/gust/config, running as the unprivileged user
# `gust` (uid 10001).

ARG DEBIAN_RELEASE=bookworm

# ---------------------------------------------------------------------------- build
FROM debian:${DEBIAN_RELEASE} AS build
ARG JOBS=2
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# scripts/setup first and alone: the package layer is cached until the script changes.
COPY scripts/setup scripts/setup
RUN scripts/setup && rm -rf /var/lib/apt/lists/*
# The sources (docker/Dockerfile.dockerignore keeps build folders and .git out).
COPY . .
# Tests and benchmarks stay out of the image; the tests run in CI (scripts/test).
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/opt/gust \
        -DGUST_BUILD_TESTS=OFF -DGUST_BUILD_BENCH=OFF \
 && cmake --build /build -j "${JOBS}" \
 && cmake --install /build --strip \
 && /opt/gust/bin/gust_topic --version \
 && mkdir -p /opt/gust/share \
 && docker/runtime-packages.sh /opt/gust/bin/gust_* > /opt/gust/share/runtime-packages.txt \
 && cp -r config /opt/gust/config \
 && cat /opt/gust/share/runtime-packages.txt

# ---------------------------------------------------------------------------- runtime
FROM debian:${DEBIAN_RELEASE}-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /opt/gust/share/runtime-packages.txt /opt/gust/share/runtime-packages.txt
RUN apt-get update -q \
 && xargs -a /opt/gust/share/runtime-packages.txt apt-get install -y -q --no-install-recommends \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/gust/bin /opt/gust/bin
COPY --from=build /opt/gust/config /opt/gust/config
# A fixed uid so files written into bind mounts (bags) have a predictable owner, and so
# every container of one host shares its Fast DDS shared-memory segments (same user).
RUN groupadd --system --gid 10001 gust \
 && useradd --system --uid 10001 --gid gust --home-dir /var/lib/gust --create-home gust \
 && mkdir -p /var/lib/gust/bags /var/lib/gust/mapping && chown gust:gust /var/lib/gust/bags /var/lib/gust/mapping \
 && /opt/gust/bin/gust_topic --version
ENV PATH=/opt/gust/bin:${PATH} \
    FASTRTPS_DEFAULT_PROFILES_FILE=/opt/gust/config/dds/local.xml
USER gust
WORKDIR /var/lib/gust
# No ENTRYPOINT: the command names the process, e.g. `gust_nmpc --config ...`.
CMD ["gust_topic", "--help"]
