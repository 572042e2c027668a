# rockdem serve in a container: Debian 12, the store on a volume at /data.
#   docker build -f deploy/Dockerfile -t rockdem .
#   docker volume create rockdem-data
#   docker run -d --name rockdem -p 127.0.0.1:8080:8080 -v rockdem-data:/data \
#              -e ROCKDEM_TOKEN="$(openssl rand -hex 24)" rockdem
# See deploy/README.md.

# --- build: the binary (portable: no -march=native, since the image runs on other CPUs) and
# the page with its one runtime package (uPlot, pinned by web/package-lock.json), installed
# under /usr/local by cmake --install.
FROM debian:12 AS build
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        build-essential cmake pkg-config git ca-certificates \
        libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libsqlite3-dev \
        libcpp-httplib-dev nlohmann-json3-dev catch2 nodejs npm \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# Only what the build reads (no build/ trees or node_modules from the host).
COPY CMakeLists.txt README.md ARCHITECTURE.md /src/
COPY cmake /src/cmake
COPY docs /src/docs
COPY deploy/rockdem.service.in /src/deploy/
COPY engine /src/engine
COPY service /src/service
COPY schema /src/schema
COPY bench /src/bench
COPY web/CMakeLists.txt web/index.html web/style.css web/package.json web/package-lock.json /src/web/
COPY web/js /src/web/js
# npm first: the build copies uPlot from web/node_modules into the page it installs.
RUN cd web && npm ci --omit=dev --no-audit --no-fund --loglevel=error
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DROCKDEM_NATIVE=OFF -DROCKDEM_BUILD_TESTS=OFF \
    && cmake --build /build -j"$(nproc)" --target rockdem rockdem_web \
    && cmake --install /build --prefix /usr/local

# --- run: the binary, the page under /usr/local/share/rockdem/web (where `rockdem serve` looks
# next to an installed binary), runtime libraries only, an unprivileged user.
FROM debian:12-slim
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        libsqlite3-0 libcpp-httplib0.11 libgomp1 sqlite3 \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --home-dir /data --shell /usr/sbin/nologin rockdem \
    && mkdir -p /data && chown rockdem:rockdem /data
COPY --from=build /usr/local/bin/rockdem /usr/local/bin/rockdem
COPY --from=build /usr/local/share/rockdem /usr/local/share/rockdem
COPY --from=build /usr/local/share/doc/rockdem /usr/local/share/doc/rockdem
USER rockdem
VOLUME /data
WORKDIR /data
EXPOSE 8080
# SIGTERM (docker stop) is the graceful stop: running jobs end as interrupted, nothing half-written.
STOPSIGNAL SIGTERM
# 0.0.0.0 inside the container only; publish the port on the host's loopback (see above) or
# behind a TLS proxy, and set ROCKDEM_TOKEN so that only holders of the token can submit jobs.
ENTRYPOINT ["/usr/local/bin/rockdem", "serve", "--db", "/data/rockdem.sqlite", "--host", "0.0.0.0", "--port", "8080"]
CMD ["--workers", "1"]
