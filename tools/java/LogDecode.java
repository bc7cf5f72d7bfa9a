/*
 * Decode every event of an LCM log with the message classes on the class path, looked up
 * by fingerprint as lcm-spy does (lcm.spy.LCMTypeDatabase), headless. Prints one line per
 * channel "CHANNEL EVENTS TYPE", then "events N decoded N unknown N failed N" (LCM's own
 * LCM_SELF_TEST probes, which every udpm start publishes untyped, are counted apart).
 * Exit status: 0 every event decoded, 1 an event had no known type or failed to decode,
 * 2 usage or unreadable log.
 *   java -cp /usr/share/java/lcm.jar:build/armchair_types.jar:build/java/tools LogDecode LOG
 */
import java.io.ByteArrayInputStream;
import java.io.DataInputStream;
import java.io.EOFException;
import java.io.IOException;
import java.util.Map;
import java.util.TreeMap;

import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class LogDecode {
    public static void main(String[] args) {
        if (args.length != 1) {
            System.err.println("usage: java -cp lcm.jar:TYPES.jar:DIR LogDecode LOG");
            System.exit(2);
        }
        Log log;
        try {
            log = new Log(args[0], "r");
        } catch (IOException e) {
            System.err.println("LogDecode: " + args[0] + ": cannot open: " + e.getMessage());
            System.exit(2);
            return;
        }
        LCMTypeDatabase db = new LCMTypeDatabase();
        Map<String, Integer> count = new TreeMap<>();
        Map<String, String> type = new TreeMap<>();
        int total = 0, unknown = 0, failed = 0, selfTest = 0;
        while (true) {
            Log.Event e;
            try {
                e = log.readNext();
            } catch (EOFException x) {
                break;
            } catch (IOException x) {
                System.err.println("LogDecode: " + args[0] + ": " + x.getMessage());
                System.exit(2);
                return;
            }
            if (e.channel.equals("LCM_SELF_TEST")) {
                selfTest++; /* LCM's own untyped probe at every udpm start, not a message */
                continue;
            }
            total++;
            long fp;
            try {
                fp = new DataInputStream(new ByteArrayInputStream(e.data)).readLong();
            } catch (IOException x) {
                unknown++;
                System.out.println("unknown " + e.channel + " (" + e.data.length + " bytes)");
                continue;
            }
            Class<?> c = db.getClassByFingerprint(fp);
            if (c == null) {
                unknown++;
                System.out.println("unknown " + e.channel + " fingerprint 0x" + Long.toHexString(fp));
                continue;
            }
            try {
                c.getConstructor(byte[].class).newInstance((Object) e.data);
            } catch (Exception x) {
                failed++;
                System.out.println("failed " + e.channel + " " + c.getName() + ": " + x);
                continue;
            }
            count.merge(e.channel, 1, Integer::sum);
            type.put(e.channel, c.getName());
        }
        for (Map.Entry<String, Integer> m : count.entrySet())
            System.out.println(m.getKey() + " " + m.getValue() + " " + type.get(m.getKey()));
        if (selfTest > 0)
            System.out.println("LCM_SELF_TEST " + selfTest + " (LCM's start-up probe, untyped)");
        System.out.println("events " + total + " decoded " + (total - unknown - failed) +
                           " unknown " + unknown + " failed " + failed);
        System.exit(unknown + failed > 0 ? 1 : 0);
    }
}
