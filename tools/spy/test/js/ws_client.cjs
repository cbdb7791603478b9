// node ws_client.cjs URL TOPIC[,TOPIC...] COUNT: a Foxglove WebSocket client (@foxglove/ws-protocol
// over `ws`) that subscribes to the topics once they are advertised, decodes each message with
// the advertised schema (@foxglove/omgidl-serialization for cdr/omgidl, JSON for json) and prints
// one JSON line per message: {"topic", "timestamp", "message"}. After COUNT messages of every
// topic it unsubscribes, prints {"done": true, ...} and exits 0. Status errors from the server
// are printed as {"status": ...}; a schema that does not parse or a message that does not decode
// ends the client with exit 1.
// For wss:// URLs, NADINE_WS_CA names the CA file the server's certificate must chain to (and its
// address must be in the certificate), NADINE_WS_CERT and NADINE_WS_KEY the client's certificate.
const fs = require("node:fs");
const npm = require("./npm_modules.cjs");
const { FoxgloveClient } = npm("@foxglove/ws-protocol");
const WebSocket = npm("ws");
const { parseIDL } = npm("@foxglove/omgidl-parser");
const { MessageReader } = npm("@foxglove/omgidl-serialization");

const [url, topicList, countText] = process.argv.slice(2);
const topics = topicList.split(",");
const wanted = Number(countText);
const tls = {};
if (process.env.NADINE_WS_CA) tls.ca = fs.readFileSync(process.env.NADINE_WS_CA);
if (process.env.NADINE_WS_CERT) tls.cert = fs.readFileSync(process.env.NADINE_WS_CERT);
if (process.env.NADINE_WS_KEY) tls.key = fs.readFileSync(process.env.NADINE_WS_KEY);
tls.rejectUnauthorized = true;  // the default, said out loud: the server's certificate is checked
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL], tls);
const client = new FoxgloveClient({ ws });
const bySubscription = new Map();  // subscription id -> {topic, decode}
const counts = Object.fromEntries(topics.map((t) => [t, 0]));
let serverInfo = null;

function print(value) {
  process.stdout.write(JSON.stringify(value, (_k, v) => (typeof v === "bigint" ? v.toString() : v)) + "\n");
}

function fail(message) {
  print({ error: message });
  process.exit(1);
}

client.on("serverInfo", (info) => {
  serverInfo = info;
  print({ serverInfo: { name: info.name, capabilities: info.capabilities } });
});
client.on("status", (status) => print({ status }));
client.on("error", (e) => fail(`websocket error: ${e && e.message ? e.message : e}`));
client.on("close", () => {
  if (!topics.every((t) => counts[t] >= wanted)) fail("the server closed the connection early");
});
client.on("advertise", (channels) => {
  print({ advertised: channels.map((c) => `${c.topic} ${c.encoding} ${c.schemaName} ${c.schemaEncoding}`) });
  // Bad requests first: the server must answer each with a status error and keep serving.
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 900, channelId: 99999 }] }));
  ws.send("not json");
  ws.send(JSON.stringify({ op: "advertise", channels: [] }));
  for (const channel of channels) {
    if (!topics.includes(channel.topic)) continue;
    let decode;
    try {
      if (channel.encoding === "cdr" && channel.schemaEncoding === "omgidl") {
        const reader = new MessageReader(channel.schemaName, parseIDL(channel.schema));
        decode = (data) => reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
      } else if (channel.encoding === "json") {
        decode = (data) => JSON.parse(new TextDecoder().decode(data));
      } else {
        fail(`${channel.topic}: cannot decode ${channel.encoding}/${channel.schemaEncoding}`);
      }
    } catch (e) {
      fail(`${channel.topic}: schema ${channel.schemaName} does not parse: ${e.message}`);
    }
    const id = client.subscribe(channel.id);
    bySubscription.set(id, { topic: channel.topic, decode });
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const sub = bySubscription.get(subscriptionId);
  if (!sub) fail(`a message for unknown subscription ${subscriptionId}`);
  if (counts[sub.topic] >= wanted) return;  // in flight before the unsubscribe
  let message;
  try {
    message = sub.decode(data);
  } catch (e) {
    fail(`${sub.topic}: a message does not decode: ${e.message}`);
  }
  ++counts[sub.topic];
  print({ topic: sub.topic, timestamp, message });
  if (counts[sub.topic] === wanted) {
    for (const [id, s] of bySubscription) if (s.topic === sub.topic) client.unsubscribe(id);
  }
  if (topics.every((t) => counts[t] >= wanted)) {
    print({ done: true, counts, server: serverInfo ? serverInfo.name : null });
    client.close();
    process.exit(0);
  }
});
