# The Baton demo image: nothing but the `baton` binary and the shared
# libraries it links against. It is built offline from `scratch` (no base
# image to pull). `run.sh` stages the build context:
#
#   rootfs/usr/local/bin/baton          the stripped binary
#   rootfs/lib/..., rootfs/lib64/...    every library `ldd` lists for it,
#                                       and the dynamic loader, at their paths
#   rootfs/tmp/                         an empty, world-writable /tmp
#
# There is no shell in the image: compose's commands run `baton` directly.
FROM scratch
# run.sh prunes the untagged images this label marks (earlier builds).
LABEL org.baton.demo=1
COPY rootfs/ /
ENV PATH=/usr/local/bin
CMD ["baton", "--help"]
