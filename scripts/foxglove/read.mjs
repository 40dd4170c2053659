// Foxglove's own libraries read fdd's MCAP (scripts/foxglove/make_bags.py writes OUT): the
// indexed and the streaming reader with CRC checks,
// every message decoded from the schemas in the file, /scan_filtered's ranges as expected.
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

const decompressHandlers = await loadDecompressHandlers();
const out = process.argv[2];
const expected = JSON.parse(readFileSync(`${out}/expected.json`, "utf8"));
const want = (v) => (v === "nan" ? NaN : v === "inf" ? Infinity : v === "-inf" ? -Infinity : v);

function readable(bytes) {
  return { size: async () => BigInt(bytes.byteLength), read: async (o, n) => bytes.subarray(Number(o), Number(o + n)) };
}

async function check(path) {
  const bytes = new Uint8Array(readFileSync(path));
  const reader = await McapIndexedReader.Initialize({ readable: readable(bytes), decompressHandlers });
  const readers = new Map();
  for (const [id, s] of reader.schemasById) readers.set(id, new MessageReader(parse(new TextDecoder().decode(s.data), { ros2: true })));
  let n = 0, scans = 0, bad = 0, seqOk = true;
  const lastSeq = new Map();
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const ch = reader.channelsById.get(m.channelId);
    const msg = readers.get(ch.schemaId).readMessage(m.data);
    n++;
    const prev = lastSeq.get(m.channelId) ?? 0;
    if (m.sequence !== prev + 1) seqOk = false;
    lastSeq.set(m.channelId, m.sequence);
    if (ch.topic === "/scan_filtered") {
      const row = expected.rows[scans++];
      expected.logged.forEach((b, k) => {
        const a = msg.ranges[b], e = want(row[k]);
        if (!(Object.is(a, e) || (Number.isNaN(a) && Number.isNaN(e)) || Math.fround(e) === a)) bad++;
      });
    }
  }
  // The streaming reader, CRCs checked record by record
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let records = 0, rec;
  while ((rec = stream.nextRecord())) records++;
  const qos = [...reader.channelsById.values()].find((c) => c.topic === "/scan_filtered").metadata.get("offered_qos_profiles");
  console.log(path.split("/").slice(-3).join("/"), JSON.stringify({ profile: reader.header.profile, messages: n, scans, mismatched_beams: bad, sequences_from_1: seqOk, stream_records: records, stream_done: stream.done(), data_crc: reader.dataSectionCrc, qos: qos.split("\n")[0] + " ... " + qos.split("\n")[2] }));
  // a flipped byte in the middle: refused
  const broken = bytes.slice(); broken[Math.floor(broken.length / 2)] ^= 0x10;
  const s2 = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  s2.append(broken);
  try { while (s2.nextRecord()); console.log("  flipped byte: NOT detected"); } catch (e) { console.log("  flipped byte detected:", e.message.slice(0, 90)); }
}
for (const d of ["humble", "jazzy"]) await check(`${out}/bags/${d}/dropout_full-0000/dropout_full-0000.mcap`);
