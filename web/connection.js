// The WebSocket to `vol2 serve`: JSON text messages both ways; each frame is
// a "frame" text message followed by the image as one binary message.
// Reconnects when the server goes away and comes back.
export class Connection {
  constructor(url, { onFrame, onMessage, onStatus }) {
    this.url = url;
    this.onFrame = onFrame;      // (header, blob)
    this.onMessage = onMessage;  // (message) for everything but frames
    this.onStatus = onStatus;    // (text)
    this.header = null;
    this.open();
  }

  open() {
    this.ws = new WebSocket(this.url);
    this.ws.binaryType = 'blob';
    this.ws.onopen = () => { this.onStatus('connected'); this.send({ type: 'hello' }); };
    this.ws.onclose = () => { this.onStatus('disconnected, retrying…'); setTimeout(() => this.open(), 1000); };
    this.ws.onmessage = (event) => this.receive(event.data);
  }

  receive(data) {
    if (data instanceof Blob) {
      if (this.header) this.onFrame(this.header, data);
      this.header = null;
      return;
    }
    const message = JSON.parse(data);
    if (message.type === 'frame') this.header = message;
    else this.onMessage(message);
  }

  send(message) {
    if (this.ws.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify(message));
  }
}
