# MAPS Console: the live console on the built-in simulator (docker compose up), or on hardware
# (docker compose --profile hardware up hardware).

# Stage 1: the dashboard's TypeScript, compiled with the packages pinned by web/package-lock.json.
FROM node:20-slim AS web
WORKDIR /web
COPY web/package.json web/package-lock.json web/tsconfig.json ./
RUN npm ci --no-audit --no-fund --loglevel=error
COPY web/src ./src
RUN npm run build && npm prune --omit=dev

# Stage 2: the console (Python 3.11, the version requirements.lock was resolved for).
FROM python:3.11-slim
WORKDIR /app
ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 NUMBA_CACHE_DIR=/tmp/numba-cache

COPY requirements.lock pyproject.toml README.md LICENSE ./
RUN pip install --no-cache-dir --disable-pip-version-check -r requirements.lock
COPY server ./server
# The league's messages (server/league/proto) compiled, as make does for a checkout.
RUN python -m grpc_tools.protoc -I . --python_out=. --pyi_out=. server/league/proto/*.proto
COPY benchmarks ./benchmarks
COPY web ./web
# The compiled page and the front-end packages it imports (d3-contour) from the first stage.
COPY --from=web /web/dist ./web/dist
COPY --from=web /web/node_modules ./web/node_modules
RUN pip install --no-cache-dir --disable-pip-version-check --no-deps --no-build-isolation -e . \
    && mkdir -p /app/recordings

EXPOSE 8000
VOLUME ["/app/recordings"]
HEALTHCHECK --interval=10s --timeout=3s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=2).status != 200)"]
# Inside the container the console listens on all interfaces; compose publishes it on the
# host's 127.0.0.1 only. SIGTERM (docker stop) halts the robots and finishes the recording.
STOPSIGNAL SIGTERM
CMD ["maps-console", "serve", "--host", "0.0.0.0", "--port", "8000", "--source", "sim", "--radio", "sim", "--record", "/app/recordings"]
