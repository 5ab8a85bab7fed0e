# Container image of the campaign host for Kubernetes (cluster/campaign-job.yaml) or any other
# engine that runs one `rapier-plant sweep --shard K/N` per task:
#
#   docker build -f cluster/Dockerfile -t ftsta-campaign:0.1.0 .
#
# (from the repository root). Two stages: the build with Rust's official image, then a slim
# Debian with just the host, the controller FMU, the scenarios and the campaigns.
#
# Not a fully static (musl) binary on purpose: the host loads FtStaController.fmu with dlopen,
# which a statically linked musl program cannot do. The binary and the FMU's shared library
# both need only the C library of the runtime stage (glibc of Debian 12).

FROM rust:1.88-bookworm AS build
WORKDIR /src
COPY . .
# `cargo xtask fmu` builds the FMUs (release) and packages target/fmu/FtStaController.fmu.
RUN cargo build --release -p rapier-plant \
 && cargo xtask fmu \
 && strip target/release/rapier-plant

FROM debian:bookworm-slim
COPY --from=build /src/target/release/rapier-plant /usr/local/bin/rapier-plant
COPY --from=build /src/target/fmu/FtStaController.fmu /opt/ftsta/FtStaController.fmu
COPY --from=build /src/scenarios /opt/ftsta/scenarios
COPY --from=build /src/campaigns /opt/ftsta/campaigns
ENV FTSTA_FMU=/opt/ftsta/FtStaController.fmu
WORKDIR /opt/ftsta
# No root needed: the FMU is unpacked into the temporary folder.
USER 65534:65534
ENTRYPOINT ["rapier-plant"]
CMD ["--help"]
