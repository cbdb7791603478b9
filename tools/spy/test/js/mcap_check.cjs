// node mcap_check.cjs FILE.mcap: reads a recording with the official MCAP TypeScript reader
// (@mcap/core) twice: indexed (summary, chunk and message indexes, chunk CRCs) and streamed
// (every record in order), checks the data section CRC with Foxglove's CRC-32, decodes every
// `cdr` message with its `omgidl` schema (@foxglove/omgidl-serialization) and every `json`
// message as JSON, and prints one JSON report on stdout. Exit 1 on any error.
const fs = require("node:fs");
const npm = require("./npm_modules.cjs");
const { McapIndexedReader, McapStreamReader } = npm("@mcap/core");
const { loadDecompressHandlers } = npm("@mcap/support");
const { crc32 } = npm("@foxglove/crc");
const { parseIDL } = npm("@foxglove/omgidl-parser");
const { MessageReader } = npm("@foxglove/omgidl-serialization");

function jsonSafe(value) {
  return JSON.parse(JSON.stringify(value, (_k, v) => (typeof v === "bigint" ? v.toString() : ArrayBuffer.isView(v) ? `<${v.byteLength} bytes>` : v)));
}

async function main() {
  const file = process.argv[2];
  const handle = await fs.promises.open(file, "r");
  const size = BigInt((await handle.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buffer = Buffer.alloc(Number(length));
      await handle.read(buffer, 0, Number(length), Number(offset));
      return new Uint8Array(buffer.buffer, buffer.byteOffset, buffer.byteLength);
    },
  };
  const decompressHandlers = await loadDecompressHandlers();
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });

  const decoders = new Map();
  const report = { file, size: Number(size), library: reader.header.library, profile: reader.header.profile, channels: {}, errors: [] };
  for (const [id, channel] of reader.channelsById) {
    const schema = reader.schemasById.get(channel.schemaId);
    report.channels[channel.topic] = {
      id,
      messageEncoding: channel.messageEncoding,
      schemaName: schema ? schema.name : "",
      schemaEncoding: schema ? schema.encoding : "",
      count: 0,
      first: null,
    };
    if (channel.messageEncoding === "cdr" && schema && schema.encoding === "omgidl") {
      try {
        const definitions = parseIDL(new TextDecoder().decode(schema.data));
        decoders.set(id, new MessageReader(schema.name, definitions));
      } catch (e) {
        report.errors.push(`${channel.topic}: schema ${schema.name} does not parse: ${e.message}`);
      }
    }
  }
  report.statistics = reader.statistics
    ? {
        messageCount: Number(reader.statistics.messageCount),
        chunkCount: reader.statistics.chunkCount,
        channelCount: reader.statistics.channelCount,
        schemaCount: reader.statistics.schemaCount,
        messageStartTime: reader.statistics.messageStartTime.toString(),
        messageEndTime: reader.statistics.messageEndTime.toString(),
        channelMessageCounts: Object.fromEntries([...reader.statistics.channelMessageCounts].map(([k, v]) => [k, Number(v)])),
      }
    : null;
  report.chunkIndexes = reader.chunkIndexes.length;
  report.compressions = [...new Set(reader.chunkIndexes.map((c) => c.compression || "none"))].sort();

  let previous = -1n;
  let indexed = 0;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    ++indexed;
    if (message.logTime < previous) report.errors.push(`message ${indexed} is out of log time order`);
    previous = message.logTime;
    const channel = reader.channelsById.get(message.channelId);
    const entry = report.channels[channel.topic];
    ++entry.count;
    let decoded;
    try {
      if (channel.messageEncoding === "json") decoded = JSON.parse(new TextDecoder().decode(message.data));
      else if (decoders.has(message.channelId)) decoded = decoders.get(message.channelId).readMessage(message.data);
      else throw new Error(`no decoder for ${channel.messageEncoding}`);
    } catch (e) {
      report.errors.push(`${channel.topic} message ${message.sequence}: does not decode: ${e.message}`);
      continue;
    }
    if (entry.first === null) {
      entry.first = jsonSafe(decoded);
      entry.firstLogTime = message.logTime.toString();
      entry.firstPublishTime = message.publishTime.toString();
    }
  }
  report.indexedMessages = indexed;

  // The whole file again, record by record, with CRC validation on.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(new Uint8Array(fs.readFileSync(file)));
  let streamed = 0;
  const opcodes = {};
  for (let record; (record = stream.nextRecord()); ) {
    opcodes[record.type] = (opcodes[record.type] ?? 0) + 1;
    if (record.type === "Message") ++streamed;
  }
  report.streamedMessages = streamed;
  report.streamDone = stream.done();
  report.records = opcodes;

  // Data End's CRC covers every byte before it.
  if (reader.dataSectionCrc !== undefined && reader.dataSectionCrc !== 0) {
    const data = fs.readFileSync(file).subarray(0, Number(reader.dataEndOffset));
    report.dataSectionCrcOk = crc32(data) === reader.dataSectionCrc;
    if (!report.dataSectionCrcOk) report.errors.push("the data section CRC does not match");
  } else {
    report.dataSectionCrcOk = null;
  }
  await handle.close();
  console.log(JSON.stringify(report));
  process.exit(report.errors.length === 0 ? 0 : 1);
}

main().catch((e) => {
  console.log(JSON.stringify({ errors: [String(e && e.stack ? e.stack : e)] }));
  process.exit(1);
});
