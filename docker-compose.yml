# MAPS Console. `docker compose up` runs the console on the built-in simulator at
# http://127.0.0.1:8000 (the link with the token is in the log); recordings land in
# ./recordings. `docker compose --profile hardware up hardware` runs it on a real camera and
# radio at http://127.0.0.1:8001 (put the camera's calibration in ./config/calibration.json).
x-healthcheck: &healthcheck
  interval: 10s
  timeout: 3s
  retries: 3
  start_period: 30s

services:
  console:
    build: .
    image: maps-console:latest
    command: ["maps-console", "serve", "--host", "0.0.0.0", "--port", "8000",
              "--source", "sim", "--radio", "sim", "--record", "/app/recordings"]
    ports:
      - "127.0.0.1:8000:8000"
    volumes:
      - ./recordings:/app/recordings
    environment:
      MAPS_CONSOLE_TOKEN: ${MAPS_CONSOLE_TOKEN:-}
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=2).status != 200)"]
    stop_signal: SIGTERM
    stop_grace_period: 5s
    restart: unless-stopped

  hardware:
    profiles: ["hardware"]
    build: .
    image: maps-console:latest
    command: ["maps-console", "serve", "--host", "0.0.0.0", "--port", "8001",
              "--source", "camera:0", "--radio", "/dev/ttyUSB0", "--baud", "115200",
              "--calibration", "/app/config/calibration.json", "--record", "/app/recordings"]
    devices:
      - /dev/ttyUSB0:/dev/ttyUSB0
      - /dev/video0:/dev/video0
    ports:
      - "127.0.0.1:8001:8001"
    volumes:
      - ./recordings:/app/recordings
      - ./config:/app/config:ro
    environment:
      MAPS_CONSOLE_TOKEN: ${MAPS_CONSOLE_TOKEN:-}
    healthcheck:
      <<: *healthcheck
      test: ["CMD", "python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8001/api/health', timeout=2).status != 200)"]
    stop_signal: SIGTERM
    stop_grace_period: 5s
