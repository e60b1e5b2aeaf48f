# One image for every Gust process (docs/deployment.md). Build from the repository root:
#   scripts/image                                     (podman, on a machine without Docker)
#   docker build -f docker/Dockerfile -t gust:latest .
# or `docker-compose -f docker/compose.yaml build`.
#
# Stage 1 (build): Debian 12 with the packages of `scripts/setup --build` (what the apps
# need to build: no test framework, benchmark library or browser), a Release build with
# the tests and benchmarks off and CI's flags, `cmake --install --strip` of the gust_*
# apps, and the list of runtime packages their shared libraries come from
# (docker/runtime-packages.sh, derived with ldd + dpkg so it cannot drift from what the
# binaries load).
# Stage 2 (runtime): Debian 12 slim with only those runtime libraries (no documentation,
# manual pages or translations, no apt lists), the stripped binaries in /opt/gust/bin, the
# configuration in /opt/gust/config, running as the unprivileged user `gust` (uid 10001).
#
# A build-time volume at /ccache (`podman build --volume DIR:/ccache`, scripts/image)
# makes the compiler go through ccache; without it the build is the same, only slower.

ARG DEBIAN_RELEASE=bookworm

# ---------------------------------------------------------------------------- build
FROM debian:${DEBIAN_RELEASE} AS build
ARG JOBS=2
# The version --version prints (the context has no .git): scripts/image passes
# `git describe`.
ARG GUST_VERSION=unknown
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# scripts/setup first and alone: the package layer is cached until the script changes.
# ccache only serves the optional /ccache volume.
COPY scripts/setup scripts/setup
RUN scripts/setup --build \
 && apt-get install -y -q --no-install-recommends ccache \
 && rm -rf /var/lib/apt/lists/*
# The sources (.dockerignore keeps build folders and .git out).
COPY . .
# Tests and benchmarks stay out of the image; the tests run in CI (scripts/test). The
# build folder is /src/build, as in a checkout, so a ccache filled by host builds
# (CCACHE_BASEDIR) serves this one too.
RUN launcher="" \
 && if [ -d /ccache ]; then \
      export CCACHE_DIR=/ccache CCACHE_BASEDIR=/src; \
      launcher="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache"; \
    fi \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/opt/gust \
        -DGUST_BUILD_TESTS=OFF -DGUST_BUILD_BENCH=OFF -DGUST_WERROR=ON \
        "-DGUST_GIT_DESCRIBE=${GUST_VERSION}" $launcher \
 && cmake --build build -j "${JOBS}" \
 && cmake --install build --strip \
 && /opt/gust/bin/gust_topic --version \
 && mkdir -p /opt/gust/share \
 && docker/runtime-packages.sh /opt/gust/bin/gust_* > /opt/gust/share/runtime-packages.txt \
 && cp -r config /opt/gust/config \
 && cat /opt/gust/share/runtime-packages.txt

# ---------------------------------------------------------------------------- runtime
FROM debian:${DEBIAN_RELEASE}-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
# No documentation, manual pages or translations from the packages below (copyright
# files stay), as Debian's slim images do.
RUN printf '%s\n' 'path-exclude=/usr/share/doc/*' 'path-include=/usr/share/doc/*/copyright' \
        'path-exclude=/usr/share/man/*' 'path-exclude=/usr/share/info/*' \
        'path-exclude=/usr/share/locale/*' 'path-exclude=/usr/share/lintian/*' \
        > /etc/dpkg/dpkg.cfg.d/gust-slim
COPY --from=build /opt/gust/share/runtime-packages.txt /opt/gust/share/runtime-packages.txt
RUN apt-get update -q \
 && xargs -a /opt/gust/share/runtime-packages.txt apt-get install -y -q --no-install-recommends \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log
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
