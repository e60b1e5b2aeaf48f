services:
  mapping:
    image: gust
    restart: sometimes
    ipc: [host]
